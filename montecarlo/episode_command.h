// `bisac episode`: one closed-loop episode of a scheme, traced slot by slot (issue 3).
#ifndef BISAC_MONTECARLO_EPISODE_COMMAND_H_
#define BISAC_MONTECARLO_EPISODE_COMMAND_H_

#include <string>
#include <vector>

#include "core/episode.h"

namespace bisac {

// The --scheme and --fixed texts of `bisac episode` into a scheme. False with
// *why = the command line's message (without "bisac episode: error: "); the
// Python module (issue 14) turns its scheme text into a scheme here too.
bool ParseSchemeArgs(const std::string& scheme_text, const std::string& fixed_text,
                     SchemeConfig* scheme, std::string* why);

// The trace header: the columns, then extras (nees, h_hat_norm), then
// the planner's missed constraint and violation [m], the position block of
// M[n|n-1] (mpp_xx_m2, mpp_xy_m2, mpp_yy_m2) and the objective value [m^2]
// (issue 13).
std::string EpisodeCsvHeader();

// One CSV row per slot, numbers printed with 17 significant digits.
std::string EpisodeCsv(const std::vector<SlotRecord>& slots);

// The one-paragraph summary printed to stderr.
std::string EpisodeSummaryText(const SchemeConfig& scheme,
                               const std::vector<SlotRecord>& slots);

// Fig. 2 of the letter: CRB at every SCA iterate of slot `slot` of the
// maneuverable episode (seed, trial), for each transmit power. CSV columns:
// tx_power_dbm, iteration, crb_m2.
std::string ConvergenceCsv(const Scenario& base, const std::vector<double>& pt_dbm,
                           int slot, std::uint64_t seed, std::uint64_t trial);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_EPISODE_COMMAND_H_
