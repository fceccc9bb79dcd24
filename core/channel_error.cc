#include "core/channel_error.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

namespace bisac {

double ChannelErrorNorm(const ChannelModel& channel, const Vec2& u_true,
                        const Vec2& u_hat, const Vec2& q1) {
  return (channel.Vector(u_true, q1) - channel.Vector(u_hat, q1)).norm();
}

double EpsPerSlot(const ChannelModel& channel, const Vec2& u_hat,
                  const Mat2& m_pos, const Vec2& q1_prev, double p,
                  const RandomStream& stream, std::uint64_t slot, int samples) {
  const Mat2 l = m_pos.llt().matrixL();
  const CVec h_hat = channel.Vector(u_hat, q1_prev);
  std::vector<double> err;
  err.reserve(samples);
  for (int i = 0; i < samples; i += 2) {
    const Eigen::Vector4d z = stream.Normals4(
        RandomPurpose::kChannelErrorSample, slot, static_cast<std::uint64_t>(i / 2));
    for (int j = 0; j < 2 && i + j < samples; ++j) {
      const Vec2 u = u_hat + l * z.segment<2>(2 * j);
      err.push_back((channel.Vector(u, q1_prev) - h_hat).norm());
    }
  }
  const int k = std::clamp(static_cast<int>(std::ceil(p * samples)) - 1, 0,
                           samples - 1);
  std::nth_element(err.begin(), err.begin() + k, err.end());
  return err[k];
}

}  // namespace bisac
