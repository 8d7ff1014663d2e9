#pragma once
// The primitives file (`stentsew: primitives/1`, DESIGN.md) and the console summary of a
// learn run. The file holds, per primitive: index, moving tool, reference frame, the GMM
// (K, priors, means, covariances over [t, x, y, z, rx, ry, rz] with the orientation as a
// rotation vector about `mean_orientation`), the cross-validation scores, the GMR
// reference trajectory (t, t_scaled, mean pose {p, q}, 6x6 covariance, spreads and R per
// step) and the durations; plus the source demonstrations (sha256 per trial), the options
// and the seed.
#include <ostream>
#include <string>

#include "geom/error.hpp"
#include "learn/primitive.hpp"

namespace stentsew::learn {

std::string primitivesToYaml(const PrimitiveSet& set);

// Strict reader: rejects another kind or a newer version, unknown or missing keys,
// primitives out of order, sizes that disagree (K vs priors/means/covariances, trajectory
// arrays), priors that are not a distribution, covariances that are not symmetric
// positive definite, time stamps that do not increase, R <= 0. Throws InputError naming
// the file and the key path with its line.
PrimitiveSet readPrimitives(const std::string& path);
PrimitiveSet parsePrimitives(const std::string& yaml_text, const std::string& name);

// SHA-256 of a file's bytes, lowercase hex (for TrialSource). InputError when unreadable.
std::string sha256OfFile(const std::string& path);

// Per primitive: tool in frame, K and the CV log-likelihood per K, duration demonstrated
// and after R, the spread ranges and the R range.
void printLearnSummary(std::ostream& out, const PrimitiveSet& set);

}  // namespace stentsew::learn
