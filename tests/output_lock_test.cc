// One process per output folder (montecarlo/output_lock.h): a live holder is
// refused with its pid and host, a dead one on this host is taken over and
// said, one from another host is never taken over and the message says how
// to remove it; `bisac run` on a locked folder exits 2, and a run's start no
// longer removes another live process's temporary files.
#include "montecarlo/output_lock.h"

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "bisac_process.h"
#include "montecarlo/atomic_file.h"

namespace bisac {
namespace {

using bisac::testing::ReadText;
using bisac::testing::RunBisac;
using bisac::testing::ScratchDir;
using bisac::testing::WriteText;

std::string LockText(long pid, const std::string& host) {
  return "pid " + std::to_string(pid) + "\nhost " + host + "\nstarted 2026-01-01T00:00:00Z\n"
         "command bisac run earlier.toml\n";
}

// The pid of a process that has ended (a child, reaped).
long DeadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

TEST(OutputLockTest, ASecondHolderIsRefusedWithThePidAndHost) {
  ScratchDir dir("lock_live");
  const std::string path = OutputLockPath(dir / "out");
  OutputLock first, second;
  std::string why, note;
  ASSERT_TRUE(first.Acquire(path, "first", &why, &note)) << why;
  EXPECT_TRUE(note.empty());
  EXPECT_NE(ReadText(path).find("pid " + std::to_string(::getpid())), std::string::npos);
  EXPECT_FALSE(second.Acquire(path, "second", &why, &note));
  EXPECT_NE(why.find("pid " + std::to_string(::getpid()) + " on host " + HostName()), std::string::npos)
      << why;
  EXPECT_NE(why.find("first"), std::string::npos) << why;  // the holder's command
  first.Release();
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(second.Acquire(path, "second", &why, &note)) << why;
}

TEST(OutputLockTest, ALiveHolderWithoutItsFlockIsStillRefused) {
  ScratchDir dir("lock_noflock");  // e.g. a file system without flock: the pid decides
  const std::string path = dir / "bisac-run.lock";
  WriteText(path, LockText(::getpid(), HostName()));
  OutputLock lock;
  std::string why, note;
  EXPECT_FALSE(lock.Acquire(path, "me", &why, &note));
  EXPECT_NE(why.find("pid " + std::to_string(::getpid())), std::string::npos) << why;
}

TEST(OutputLockTest, AStaleLockOnThisHostIsTakenOverAndSaid) {
  ScratchDir dir("lock_stale");
  const std::string path = dir / "bisac-run.lock";
  const long dead = DeadPid();
  WriteText(path, LockText(dead, HostName()));
  OutputLock lock;
  std::string why, note;
  ASSERT_TRUE(lock.Acquire(path, "me", &why, &note)) << why;
  EXPECT_NE(note.find("took over"), std::string::npos) << note;
  EXPECT_NE(note.find("pid " + std::to_string(dead)), std::string::npos) << note;
  EXPECT_NE(ReadText(path).find("pid " + std::to_string(::getpid())), std::string::npos);
}

TEST(OutputLockTest, ALockFromAnotherHostIsNeverTakenOver) {
  ScratchDir dir("lock_host");
  const std::string path = dir / "bisac-run.lock";
  const std::string text = LockText(DeadPid(), "other-node-17");  // its pid means nothing here
  WriteText(path, text);
  OutputLock lock;
  std::string why, note;
  EXPECT_FALSE(lock.Acquire(path, "me", &why, &note));
  EXPECT_NE(why.find("on host other-node-17"), std::string::npos) << why;
  EXPECT_NE(why.find("once that run is known to be gone"), std::string::npos) << why;
  EXPECT_NE(why.find("rm " + path), std::string::npos) << why;
  EXPECT_EQ(ReadText(path), text);  // untouched
}

TEST(OutputLockTest, BisacRunOnALockedFolderExitsTwoNamingTheHolder) {
  ScratchDir dir("lock_cli");
  OutputLock held;
  std::string why, note;
  ASSERT_TRUE(held.Acquire(OutputLockPath(dir / "out"), "the test", &why, &note)) << why;
  const std::string campaign = std::string(BISAC_SOURCE_DIR) + "/montecarlo/campaigns/smoke.toml";
  const auto shards = RunBisac({"run", campaign, "--trials", "4", "--shard", "0/1", "--out",
                                dir / "shards", "--quiet"}, dir.path());
  ASSERT_EQ(shards.status, 0) << shards.err;
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run", campaign, "--trials", "4", "--out", dir / "out"},
        std::vector<std::string>{"merge", dir / "shards", "--out", dir / "out"}}) {
    const auto r = RunBisac(args, dir.path());
    EXPECT_EQ(r.status, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("pid " + std::to_string(::getpid()) + " on host " + HostName()),
              std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out/summary.csv"));
  }
  // Shards of one folder each take their own lock: they run side by side.
  const auto shard = RunBisac({"run", campaign, "--trials", "4", "--shard", "0/2", "--out",
                               dir / "out", "--quiet"}, dir.path());
  EXPECT_EQ(shard.status, 0) << shard.err;
  held.Release();
  const auto free = RunBisac({"run", campaign, "--trials", "4", "--out", dir / "out", "--quiet"},
                             dir.path());
  EXPECT_EQ(free.status, 0) << free.err;
  EXPECT_FALSE(std::filesystem::exists(OutputLockPath(dir / "out")));  // released at the end
}

TEST(OutputLockTest, StaleTemporariesOfALiveProcessAreKept) {
  ScratchDir dir("lock_tmp");
  const std::string target = dir / "summary.csv";
  const std::string live = target + ".tmp." + std::to_string(::getpid());
  const std::string dead = target + ".tmp." + std::to_string(DeadPid());
  WriteText(live, "being written");
  WriteText(dead, "left by a kill");
  RemoveStaleTemporaries(target);
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_FALSE(std::filesystem::exists(dead));
}

}  // namespace
}  // namespace bisac
