// Channel prediction error and its bound (SPEC section 3; the letter's eq. 16-17).
//
//   h_hat[n|n-1] = h(u_hat[n|n-1], q1[n]),   dh = h(u[n], q1[n]) - h_hat[n|n-1],
//   |dh|^2 <= eps^2,  eps = psi |M[n|n-1]|_F   (Frobenius norm of the 4x4
//   prediction covariance; erratum E10 keeps the mixed units as written).
#ifndef BISAC_CORE_CHANNEL_ERROR_H_
#define BISAC_CORE_CHANNEL_ERROR_H_

#include <cstdint>

#include "core/channel.h"
#include "core/geometry.h"
#include "core/random.h"

namespace bisac {

// |dh| = |h(u_true, q1) - h(u_hat, q1)|.
double ChannelErrorNorm(const ChannelModel& channel, const Vec2& u_true,
                        const Vec2& u_hat, const Vec2& q1);

// eps = psi |M_pred|_F.
inline double EpsFromPsi(double psi, const Cov4& m_pred) {
  return psi * m_pred.norm();
}

// Variant channel_error_bound = per_slot: the p-quantile of |dh| for
// u ~ N(u_hat, M_pos) with UAV-1 at q1_prev, estimated from `samples` draws of
// the stream (purpose kChannelErrorSample, this slot), the order statistic
// ceil(p samples). Needs no psi; the letter does not have it.
double EpsPerSlot(const ChannelModel& channel, const Vec2& u_hat,
                  const Mat2& m_pos, const Vec2& q1_prev, double p,
                  const RandomStream& stream, std::uint64_t slot,
                  int samples = 512);

}  // namespace bisac

#endif  // BISAC_CORE_CHANNEL_ERROR_H_
