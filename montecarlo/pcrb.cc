#include "montecarlo/pcrb.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace bisac {

std::vector<double> PcrbPosition(const Cov4& g, const Cov4& q, const Cov4& m1,
                                 const std::vector<Fim2>& mean_fim) {
  std::vector<double> out;
  out.reserve(mean_fim.size());
  if (mean_fim.empty()) return out;
  // Work with the bound P[n] = J[n]^-1 and invert the small symmetric
  // matrices by LDLT: J[n] = (Q + G P[n-1] G^T)^-1 + F_n.
  Cov4 p = m1;
  out.push_back(p(0, 0) + p(1, 1));
  bool broken = false;
  for (std::size_t i = 1; i < mean_fim.size(); ++i) {
    const Fim2& f = mean_fim[i];
    if (broken || !std::isfinite(f.pa) || !std::isfinite(f.pb) || !std::isfinite(f.pc)) {
      broken = true;
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    Cov4 prior = g * p * g.transpose() + q;
    prior = 0.5 * (prior + prior.transpose()).eval();
    const Eigen::LLT<Cov4> prior_llt(prior);
    if (prior_llt.info() != Eigen::Success) {
      broken = true;
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    Cov4 j = prior_llt.solve(Cov4::Identity());
    j(0, 0) += f.pa;
    j(1, 1) += f.pb;
    j(0, 1) += f.pc;
    j(1, 0) += f.pc;
    j = 0.5 * (j + j.transpose()).eval();
    const Eigen::LLT<Cov4> j_llt(j);
    if (j_llt.info() != Eigen::Success) {
      broken = true;
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    p = j_llt.solve(Cov4::Identity());
    out.push_back(p(0, 0) + p(1, 1));
  }
  return out;
}

}  // namespace bisac
