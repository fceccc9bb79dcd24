// Robust SNR constraint (SPEC section 4; the letter's eq. 18, 29-34, erratum
// E4): gamma >= gamma_c for every channel error |dh| <= eps, with the MRT
// beamformer f = h_hat / |h_hat|.
//
// The S-procedure condition: there is mu >= 0 with
//
//   [ mu I + F      F h_hat                                   ]
//   [ h_hat^H F     h_hat^H F h_hat - gamma_c sigma_c^2/Pt - mu eps^2 ]  >= 0,
//
// F = f f^H. With one constraint the S-lemma is lossless, and the Schur
// complement (F a rank-one projector) reduces it to
//   max_mu |h_hat|^2 mu/(1+mu) - mu eps^2 = (|h_hat| - eps)^2 >= gamma_c sigma_c^2/Pt,
// attained at mu* = |h_hat|/eps - 1: the closed form |h_hat| >= eps + sqrt(gamma_c sigma_c^2/Pt).
#ifndef BISAC_CORE_ROBUST_SNR_H_
#define BISAC_CORE_ROBUST_SNR_H_

#include "core/channel.h"

namespace bisac {

// The communication requirement of one slot in linear units.
struct SnrRequirement {
  double gamma_c = 0.0;    // SNR threshold, linear
  double pt_w = 1.0;       // transmit power [W]
  double noise_w = 1.0;    // sigma_c^2 [W]
  // t = gamma_c sigma_c^2 / Pt, the gain |h^H f|^2 the worst case must keep.
  double RequiredWorstGain() const { return gamma_c * noise_w / pt_w; }
};

SnrRequirement MakeSnrRequirement(const ChannelModel& channel, double gamma_c_db);

// Worst-case SNR over |dh| <= eps with f = h_hat/|h_hat|:
// Pt max(|h_hat| - eps, 0)^2 / sigma_c^2 (linear).
double WorstCaseSnr(double h_hat_norm, double eps, double pt_w, double noise_w);

// Closed form: |h_hat| >= eps + sqrt(gamma_c sigma_c^2 / Pt).
bool RobustSnrClosedForm(double h_hat_norm, double eps, const SnrRequirement& req);

struct LmiResult {
  bool feasible = false;
  double mu = 0.0;           // the best multiplier found
  double min_eigenvalue = 0.0;  // of the LMI matrix after the congruence scaling
  int evaluations = 0;       // eigen-decompositions used
};

// The S-procedure LMI feasibility test, independent of the closed form: the
// (Nt+1)x(Nt+1) Hermitian matrix is built explicitly (scaled by the
// congruence diag(I, 1/s), s = max(|h_hat|, eps, sqrt(t)), which preserves
// definiteness) and its smallest eigenvalue (Eigen) is maximized over
// mu = exp(z), z in [-60, 60], by golden-section search (the smallest
// eigenvalue of a matrix affine in mu is concave in mu, hence unimodal in z),
// plus mu = 0. Feasible when the best smallest eigenvalue is >= -tolerance.
LmiResult RobustSnrLmi(const CVec& h_hat, double eps, const SnrRequirement& req,
                       double tolerance = 1e-13);

// The set of UAV-1 positions meeting the robust constraint, as a function of
// the horizontal distance r from UAV-1 to the predicted target (|h_hat|^2 =
// gain(d), d = sqrt(r^2 + H1^2), depends on q1 only through d).
struct RobustDisc {
  double required_gain = 0.0;  // (eps + sqrt(t))^2
  // True when the gain decreases monotonically in d (always with
  // los_angle = elevation), so the feasible set is the disc r <= r_max_m.
  bool is_disc = true;
  // False when no distance meets the constraint (the target is out of reach).
  bool reachable = true;
  double r_max_m = 0.0;  // largest feasible horizontal distance [m]; +inf if unbounded
  double d_max_m = 0.0;  // the slant range at r_max_m [m]
  // ComputeRobustDiscWithin only: the constraint holds out to r_max_m, which
  // is then not the set's boundary but a truncation beyond UAV-1's reach.
  bool truncated = false;
};

// The truncation's margin beyond the reach (ComputeRobustDiscWithin): a point
// meeting its mobility disc to any tolerance below it lies inside r_max_m.
inline constexpr double kReachMargin = 1e-6;

// Computes the feasible distances for channel error bound eps. With
// los_angle = elevation the gain is strictly decreasing in d and r_max is
// found by safeguarded Newton steps in ln d, started from a per-channel table
// of the gain's inverse, to the bracket width 1e-13 d with the feasible end
// returned (every feasibility decision by the exact Gain); otherwise the gain is scanned on a log grid of d in
// [H1, 1e4 H1] (4096 points), r_max is the largest feasible grid point refined
// by the same root finder, and is_disc says whether every grid point below it is feasible.
RobustDisc ComputeRobustDisc(const ChannelModel& channel, LosAngle los_angle,
                             double eps, const SnrRequirement& req);

// ComputeRobustDisc for a slot in which UAV-1 cannot be farther than
// r_reach_m [m] from the predicted target (|p1 - u_hat| + Vmax dT; held:
// |p1 - u_hat|). With los_angle = elevation, when the constraint holds at
// r_t = r_reach_m (1 + kReachMargin), so at every reachable distance, the
// boundary is not located: the result is the disc truncated at r_t
// (truncated = true, r_max_m = r_t, d_max_m its slant range), decided by the
// inverse table's nodes or one exact Gain. Otherwise, and with any other
// los_angle, the same disc as ComputeRobustDisc, bit-identical.
RobustDisc ComputeRobustDiscWithin(const ChannelModel& channel, LosAngle los_angle,
                                   double eps, const SnrRequirement& req, double r_reach_m);

}  // namespace bisac

#endif  // BISAC_CORE_ROBUST_SNR_H_
