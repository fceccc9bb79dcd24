// Tests of the planner interface and registry (core/planner.h,
// core/planner_registry.h; issue 13): the letter's schemes behind the
// registry do at every slot what the closed scheme enum did (re-solved slot
// by slot with the optimizer, and golden values of the old code), the pcrb
// objective puts A = (M[n|n-1]_pos)^-1 into the slot problem, the episode's
// objective_value is the CRB (crb) or trace((A + P)^-1) (pcrb), and
// `bisac eval --mpp` reports pcrb_m2 against a closed form.
#include "core/planner.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/channel.h"
#include "core/channel_error.h"
#include "core/crb.h"
#include "core/episode.h"
#include "core/planner_registry.h"
#include "core/robust_snr.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "montecarlo/eval_command.h"

namespace bisac {
namespace {

std::unique_ptr<Planner> StaticFactory(const Scenario& s) { return CreatePlanner("static", s); }

TEST(PlannerRegistry, ListsTheLetterSchemesAndTheBaseline) {
  const std::vector<std::string> names = PlannerNames();
  for (const char* n : {"static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable",
                        "non_robust", "geometric"}) {
    EXPECT_NE(FindPlanner(n), nullptr) << n;
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  EXPECT_EQ(FindPlanner("semi_dynamic_f1")->fixed, "f1");
  EXPECT_EQ(FindPlanner("semi_dynamic_f2")->fixed, "f2");
  EXPECT_EQ(FindPlanner("maneuverable")->fixed, "none");
  EXPECT_EQ(FindPlanner("semi_dynamic"), nullptr);
  std::string why;
  EXPECT_EQ(CreatePlanner("nope", Scenario(), &why), nullptr);
  EXPECT_NE(why.find("unknown planner 'nope': must be one of static, "), std::string::npos) << why;
  EXPECT_THROW(Episode(Scenario(), SchemeConfig{"nope"}), std::invalid_argument);
}

TEST(PlannerRegistry, RejectsTakenAndMalformedNames) {
  std::string why;
  EXPECT_FALSE(RegisterPlanner({"maneuverable", "", StaticFactory, "none"}, &why));
  EXPECT_NE(why.find("already registered"), std::string::npos) << why;
  EXPECT_FALSE(RegisterPlanner({"Bad Name", "", StaticFactory, "none"}, &why));
  EXPECT_NE(why.find("a-z, 0-9 and _"), std::string::npos) << why;
  EXPECT_FALSE(RegisterPlanner({"no_factory", "", nullptr, "none"}, &why));
  EXPECT_NE(why.find("no factory"), std::string::npos) << why;
  EXPECT_TRUE(RegisterPlanner({"static_again_for_test", "", StaticFactory, "none"}, &why)) << why;
  const PlannerInfo* info = FindPlanner("static_again_for_test");
  ASSERT_NE(info, nullptr);
  // The address stays valid when more planners are registered.
  EXPECT_TRUE(RegisterPlanner({"static_third_for_test", "", StaticFactory, "none"}, &why));
  EXPECT_EQ(FindPlanner("static_again_for_test"), info);
}

// The closed enum's Episode::Run (f852d8c) chose, at every slot n >= 2: eps =
// 0 for non_robust, else psi |M[n|n-1]|_F; for static q[n] = q[n-1] with the
// robust SNR closed form as feasibility; otherwise ScaOptimizer::Solve of the
// slot problem (u_hat, q[n-1], eps, gamma_c, Vmax dT, d_min, UAV-2 moved
// unless semi-dynamic), from q[1] = (q1[1], q2[1]) with UAV-2 at q2^f for
// semi-dynamic. Re-solving every recorded slot that way must give the
// recorded positions bit for bit (the solver is deterministic).
struct OldScheme {
  const char* name;
  bool optimized, move_uav2, robust;
  int fixed;  // 0: none, 1: q2^f1, 2: q2^f2
};

TEST(PlannerEquivalence, EverySlotIsWhatTheSchemeEnumChose) {
  const OldScheme schemes[] = {{"static", false, false, true, 0},
                               {"semi_dynamic_f1", true, false, true, 1},
                               {"semi_dynamic_f2", true, false, true, 2},
                               {"maneuverable", true, true, true, 0},
                               {"non_robust", true, true, false, 0}};
  for (const std::optional<double> gamma : {std::optional<double>(), std::optional<double>(25.0),
                                            std::optional<double>(38.0)}) {
    Scenario s;
    s.num_slots = 12;
    s.snr_threshold_db = gamma;
    const ScaOptimizer sca(s, ScaOptions::FromScenario(s));
    const ChannelModel channel(s);
    for (const OldScheme& o : schemes) {
      SCOPED_TRACE(std::string(o.name) + " at gamma_c " + (gamma ? std::to_string(*gamma) : "off"));
      const std::vector<SlotRecord> rec = Episode(s, SchemeConfig{o.name}).Run(11, 2);
      const Vec2 q2_start = o.fixed == 1   ? s.uav2_fixed1_m
                            : o.fixed == 2 ? s.uav2_fixed2_m
                                           : s.uav2_start_m;
      EXPECT_EQ(rec[0].q.q1, s.uav1_start_m);
      EXPECT_EQ(rec[0].q.q2, q2_start);
      for (std::size_t i = 1; i < rec.size(); ++i) {
        const SlotRecord& r = rec[i];
        EXPECT_EQ(r.eps, o.robust ? EpsFromPsi(s.psi, r.m_pred) : 0.0);
        if (!o.optimized) {
          EXPECT_EQ(r.q.q1, rec[i - 1].q.q1);
          EXPECT_EQ(r.q.q2, rec[i - 1].q.q2);
          EXPECT_EQ(r.sca_iters, 0);
          const bool ok = !gamma || RobustSnrClosedForm(r.h_hat_norm, r.eps,
                                                        MakeSnrRequirement(channel, *gamma));
          EXPECT_EQ(r.feasible, ok);
          continue;
        }
        SlotProblem p;
        p.u_hat = PositionOf(r.x_pred);
        p.previous = rec[i - 1].q;
        p.move_uav2 = o.move_uav2;
        p.eps = r.eps;
        p.snr_threshold_db = gamma;
        p.max_step_m = s.max_speed_mps * s.slot_s;
        p.min_separation_m = s.min_separation_m;
        ScaSummary summary;
        const UavPair q = sca.Solve(p, &summary);
        EXPECT_EQ(r.q.q1, q.q1) << "slot " << r.slot;
        EXPECT_EQ(r.q.q2, q.q2) << "slot " << r.slot;
        EXPECT_EQ(r.sca_iters, summary.iterations);
        EXPECT_EQ(r.feasible, summary.feasible);
        EXPECT_EQ(r.unmet, summary.unmet);
      }
    }
  }
}

// Golden values of the scheme enum's code (f852d8c, GCC 12 -O2 x86-64),
// produced with
//   bisac episode --scheme static --seed 3 --trial 1 --gamma-c-db 25 --trace t.csv
// and read from slot 30 of t.csv: the EKF, the truth draws and the channel
// path of a planner-free scheme, to the bit. (The SCA schemes are checked
// against the optimizer itself above, so they survive a change of the SCA.)
TEST(PlannerEquivalence, StaticEpisodeKeepsTheGoldenValuesOfTheEnumCode) {
  Scenario s;
  s.snr_threshold_db = 25.0;
  const std::vector<SlotRecord> rec = Episode(s, SchemeConfig{"static"}).Run(3, 1);
  ASSERT_EQ(rec.size(), 30u);
  const SlotRecord& r = rec.back();
  EXPECT_EQ(r.x_hat[0], 180.29404976797599);
  EXPECT_EQ(r.x_hat[1], 242.98186721754627);
  EXPECT_EQ(r.crb_pred_m2, 1.0255793509102935);
  EXPECT_EQ(r.crb_true_m2, 1.0179461867136361);
  EXPECT_EQ(r.snr_db, 22.695878388675062);
  EXPECT_EQ(r.eps, 1.4565883366850379e-06);
  EXPECT_EQ(r.nees, 1.9915018799417634);
  EXPECT_FALSE(r.feasible);
}

// A 4x4 prediction covariance with a correlated position block.
Cov4 SomePrediction() {
  Cov4 m = Cov4::Zero();
  m << 1.7, 0.4, 0.3, 0.1,  //
      0.4, 0.9, 0.05, 0.2,  //
      0.3, 0.05, 0.6, 0.0,  //
      0.1, 0.2, 0.0, 0.55;
  return m;
}

TEST(PriorAwareObjective, TheSlotProblemCarriesTheInverseOfThePositionBlock) {
  Scenario s;
  PlannerContext c;
  c.u_hat = Vec2(100, 100);
  c.m_pred = SomePrediction();
  c.previous = {Vec2(140, 100), Vec2(120, 200)};
  c.eps = 1e-6;
  c.scenario = &s;
  EXPECT_EQ(MakeSlotProblem(c, true).prior_information, Mat2::Zero());  // crb
  s.objective = Objective::kPcrb;
  const SlotProblem p = MakeSlotProblem(c, true);
  // By hand: [[1.7, 0.4], [0.4, 0.9]]^-1 = [[0.9, -0.4], [-0.4, 1.7]] / (1.53 - 0.16).
  const double det = 1.7 * 0.9 - 0.4 * 0.4;
  EXPECT_NEAR(p.prior_information(0, 0), 0.9 / det, 1e-15);
  EXPECT_NEAR(p.prior_information(0, 1), -0.4 / det, 1e-15);
  EXPECT_NEAR(p.prior_information(1, 0), -0.4 / det, 1e-15);
  EXPECT_NEAR(p.prior_information(1, 1), 1.7 / det, 1e-15);
  // Only the prior differs from the crb problem.
  EXPECT_EQ(p.u_hat, c.u_hat);
  EXPECT_EQ(p.eps, c.eps);
  EXPECT_EQ(p.max_step_m, 10.0);
  EXPECT_EQ(p.min_separation_m, 40.0);
  // A singular block carries no usable prior: zero, not inf.
  Cov4 singular = SomePrediction();
  singular.topLeftCorner<2, 2>() << 1.0, 1.0, 1.0, 1.0;
  EXPECT_EQ(InverseOfPositionBlock(singular), Mat2::Zero());
}

// The episode's objective_value: the CRB itself with crb; with pcrb the
// trace of the explicitly inverted (A + P), A inverted by Eigen's general
// inverse (an independent route from the adjugate in planner.cc). Error
// budget: both are a handful of roundings of numbers of condition <= 1e3,
// so 1e-12 relative.
TEST(PriorAwareObjective, EpisodeRecordsTheObjectiveAtTheChosenPositions) {
  for (const Objective objective : {Objective::kCrb, Objective::kPcrb}) {
    Scenario s;
    s.num_slots = 8;
    s.objective = objective;
    const CrbModel crb(s);
    for (const char* name : {"maneuverable", "geometric", "static"}) {
      for (const SlotRecord& r : Episode(s, SchemeConfig{name}).Run(5, 0)) {
        const Vec2 u_hat = PositionOf(r.x_pred);
        if (objective == Objective::kCrb) {
          EXPECT_EQ(r.objective_value, r.crb_pred_m2) << name << " slot " << r.slot;
          continue;
        }
        const Mat2 a = Mat2(r.m_pred.topLeftCorner<2, 2>()).inverse();
        const double expected = (a + crb.Fim(u_hat, r.q).Matrix()).inverse().trace();
        EXPECT_NEAR(r.objective_value, expected, 1e-12 * expected) << name << " slot " << r.slot;
        EXPECT_LT(r.objective_value, r.crb_pred_m2);  // a prior only adds information
      }
    }
  }
}

// Until the optimizer honours SlotProblem::prior_information, a pcrb episode
// flies the crb trajectory; afterwards it must differ. Either way the two
// share the truth and the first slot.
TEST(PriorAwareObjective, PcrbEpisodeSharesTheDrawsOfTheCrbEpisode) {
  Scenario s;
  s.num_slots = 6;
  const std::vector<SlotRecord> crb = Episode(s, SchemeConfig{"maneuverable"}).Run(9, 4);
  s.objective = Objective::kPcrb;
  const std::vector<SlotRecord> pcrb = Episode(s, SchemeConfig{"maneuverable"}).Run(9, 4);
  for (std::size_t i = 0; i < crb.size(); ++i) EXPECT_EQ(crb[i].x_true, pcrb[i].x_true);
  EXPECT_EQ(crb[1].x_pred, pcrb[1].x_pred);
}

// Where the prior is large against the slot's information (semi_dynamic_f2:
// UAV-2 fixed ~370 m away, the prior's variance along its bearing several m^2)
// pcrb must fly another trajectory than crb. Measured on seed 13, trial 641
// (docs/optimizer.md, "Why pcrb hurts"): crb keeps the bearings of UAV-1 and
// UAV-2 from u_hat 90 deg apart in every slot; pcrb turns UAV-1 toward the
// prior's weak axis, to ~3-40 deg apart by slots 4-8. Asserted: the same
// draws and slot-2 prior; UAV-1 more than 10 m apart in some slot; crb's
// bearings within 2 deg of orthogonal throughout, pcrb's below 45 deg at some
// slot; and at slot 2 (one prior for both) each choice is at least as good as
// the other's on its own objective, to the SCA's tolerance (the pcrb value
// recomputed by an explicit inverse).
TEST(PriorAwareObjective, PcrbEpisodeDiffersFromCrbWhereThePriorIsLarge) {
  Scenario s;
  s.num_slots = 12;
  s.snr_threshold_db = 25.0;
  const SchemeConfig f2{"semi_dynamic_f2"};
  const std::vector<SlotRecord> crb = Episode(s, f2).Run(13, 641);
  s.objective = Objective::kPcrb;
  const std::vector<SlotRecord> pcrb = Episode(s, f2).Run(13, 641);
  ASSERT_EQ(crb.size(), pcrb.size());
  EXPECT_EQ(crb[1].x_pred, pcrb[1].x_pred);
  EXPECT_EQ(crb[1].m_pred, pcrb[1].m_pred);
  auto gap_deg = [](const SlotRecord& r) {
    const Vec2 u = PositionOf(r.x_pred);
    const Vec2 a = (u - r.q.q1).normalized(), b = (u - r.q.q2).normalized();
    return std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / 3.14159265358979323846;
  };
  double apart_m = 0.0, pcrb_min_gap = 90.0;
  for (std::size_t i = 1; i < crb.size(); ++i) {
    EXPECT_EQ(crb[i].x_true, pcrb[i].x_true);
    EXPECT_NEAR(gap_deg(crb[i]), 90.0, 2.0) << "crb slot " << crb[i].slot;
    apart_m = std::max(apart_m, (crb[i].q.q1 - pcrb[i].q.q1).norm());
    pcrb_min_gap = std::min(pcrb_min_gap, gap_deg(pcrb[i]));
  }
  EXPECT_GT(apart_m, 10.0);
  EXPECT_LT(pcrb_min_gap, 45.0);
  const CrbModel model(s);
  const Vec2 u_hat = PositionOf(crb[1].x_pred);
  const Mat2 a = Mat2(crb[1].m_pred.topLeftCorner<2, 2>()).inverse();
  auto posterior = [&](const UavPair& q) { return (a + model.Fim(u_hat, q).Matrix()).inverse().trace(); };
  // Within the SCA's stopping tolerance eta = 1e-4 (a local method stops
  // within eta of a stationary point).
  EXPECT_LE(posterior(pcrb[1].q), posterior(crb[1].q) * (1 + 1e-4));
  EXPECT_LE(crb[1].crb_pred_m2, pcrb[1].crb_pred_m2 * (1 + 1e-4));
  EXPECT_GT((crb[1].q.q1 - pcrb[1].q.q1).norm(), 0.1);
}

// bisac eval --mpp: u = (0, 0), q1 = (40, 0), q2 = (0, 40), H = 50 m: the legs
// are orthogonal, so P = diag(w r^2, w r^2) with r = 40 m, w = kappa / d^6,
// d^2 = 4100 m^2, kappa = G Pt Nt Nr |xi|^2 / (c^2 a_tau^2 sigma_r^2) =
// 10 * 10 * 256 * 1e-6 / (299792458^2 * 1.44e-14 * 1e-14) = 1.978e9 1/m^2,
// so w r^2 = 45.92 1/m^2. With M_pos = diag(0.05, 0.2) m^2, A = diag(20, 5):
// pcrb = 1/(20 + w r^2) + 1/(5 + w r^2) = 0.01517 + 0.01965 m^2.
TEST(PriorAwareObjective, EvalReportsThePcrbOfTheClosedForm) {
  const double c = 299792458.0;
  const double kappa = 10.0 * 10.0 * 256.0 * 1e-6 / (c * c * 1.44e-14 * 1e-14);
  const double info = kappa / std::pow(4100.0, 3) * 1600.0;
  const double expected = 1.0 / (20.0 + info) + 1.0 / (5.0 + info);
  EXPECT_NEAR(expected, 0.0348, 1e-4);  // the hand value above
  std::ostringstream out, err;
  ASSERT_EQ(EvalCommandMain({"--u", "0,0", "--q1", "40,0", "--q2", "0,40", "--mpp",
                             "0.05,0,0.2", "--objective", "pcrb"},
                            out, err),
            0)
      << err.str();
  const nlohmann::json j = nlohmann::json::parse(out.str());
  // Error budget: kappa from rounded dB conversions (-110 dBm, 40 dBm) and
  // a few roundings in the FIM: 1e-12 relative.
  EXPECT_NEAR(j["pcrb_m2"].get<double>(), expected, 1e-12 * expected);
  EXPECT_NEAR(j["crb_m2"].get<double>(), 2.0 / info, 1e-12 * 2.0 / info);
  EXPECT_EQ(j["objective"], "pcrb");
  EXPECT_EQ(j["objective_value_m2"].get<double>(), j["pcrb_m2"].get<double>());
}

TEST(PriorAwareObjective, EvalRejectsABadCovarianceBlock) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"1,2", "must be three finite numbers XX,XY,YY"},
      {"1,0,2,3", "must be three finite numbers XX,XY,YY"},
      {"1,nan,2", "must be three finite numbers XX,XY,YY"},
      {"1,2,1", "must be a positive-definite covariance block"},
      {"-1,0,1", "must be a positive-definite covariance block"},
      {"0,0,0", "must be a positive-definite covariance block"}};
  for (const auto& [mpp, message] : bad) {
    std::ostringstream out, err;
    EXPECT_EQ(EvalCommandMain({"--u", "0,0", "--q1", "40,0", "--q2", "0,40", "--mpp", mpp}, out,
                              err),
              2)
        << mpp;
    EXPECT_NE(err.str().find("--mpp = '" + mpp + "': " + message), std::string::npos) << err.str();
  }
  std::ostringstream out, err;
  EXPECT_EQ(EvalCommandMain({"--u", "0,0", "--q1", "40,0", "--q2", "0,40", "--objective", "pcrb"},
                            out, err),
            2);
  EXPECT_NE(err.str().find("--objective = 'pcrb': needs --mpp"), std::string::npos) << err.str();
  EXPECT_EQ(EvalCommandMain({"--u", "0,0", "--q1", "40,0", "--q2", "0,40", "--objective", "x"},
                            out, err),
            2);
  EXPECT_NE(err.str().find("--objective = 'x': must be crb or pcrb"), std::string::npos);
}

}  // namespace
}  // namespace bisac
