// MPI (issue 7; built with BISAC_WITH_MPI): `mpirun -n K bisac run --mpi`
// writes the same summary.csv as one process, to the byte.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bisac_process.h"
#include "cluster_campaigns.h"

namespace bisac {
namespace {

using bisac::testing::BisacBinary;
using bisac::testing::Child;
using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;

const char* const kCampaign = bisac::testing::kClusterCampaign;
const char* const kCalibrated = bisac::testing::kClusterCalibrated;

// mpirun -n K (oversubscribed; as root it needs --allow-run-as-root).
int MpiRun(int ranks, const std::vector<std::string>& args, const std::string& scratch,
           std::string* err) {
  std::vector<std::string> full = {BISAC_MPIEXEC, "-n", std::to_string(ranks), "--oversubscribe"};
  if (::geteuid() == 0) full.push_back("--allow-run-as-root");
  full.push_back(BisacBinary());
  full.insert(full.end(), args.begin(), args.end());
  const std::string err_path = scratch + "/mpi_stderr.txt";
  Child child(full, err_path);
  const int status = child.Wait(std::chrono::minutes(5));
  *err = ReadText(err_path);
  return status;
}

TEST(MpiTest, TwoAndThreeRanksWriteTheOneProcessSummary) {
  ScratchDir dir("mpi");
  const std::string file = dir / "mpi.toml";
  WriteText(file, kCampaign);
  const auto r = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string summary = ReadText(dir / "one/summary.csv");
  ASSERT_FALSE(summary.empty());
  for (int k : {2, 3}) {
    const std::string out = dir / ("mpi" + std::to_string(k));
    std::string err;
    ASSERT_EQ(MpiRun(k, {"run", file, "--mpi", "--threads", "1", "--out", out, "--quiet"},
                     dir.path(), &err),
              0)
        << err;
    EXPECT_EQ(ReadText(out + "/summary.csv"), summary) << k << " ranks";
    const nlohmann::json meta = nlohmann::json::parse(ReadText(out + "/meta.json"));
    EXPECT_EQ(meta["distribution"]["mode"], "mpi");
    EXPECT_EQ(meta["distribution"]["ranks"], k);
  }
}

TEST(MpiTest, CalibratedPsiAndPerTrialRowsUnderTwoRanks) {
  ScratchDir dir("mpi_cal");
  const std::string file = dir / "cal.toml";
  WriteText(file, kCalibrated);
  const auto r = RunBisac({"run", file, "--out", dir / "one", "--quiet"}, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  std::string err;
  ASSERT_EQ(MpiRun(2, {"run", file, "--mpi", "--threads", "1", "--out", dir / "m", "--quiet"},
                   dir.path(), &err),
            0)
      << err;
  EXPECT_EQ(ReadText(dir / "m/summary.csv"), ReadText(dir / "one/summary.csv"));
  EXPECT_EQ(ReadText(dir / "m/trials.csv"), ReadText(dir / "one/trials.csv"));
}

}  // namespace
}  // namespace bisac
