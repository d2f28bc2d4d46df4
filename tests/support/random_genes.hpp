// In-range random parameter genes, for tests that drive functions with arbitrary genes.
#pragma once

#include "cgpip/functions.hpp"
#include "cgpip/rng.hpp"

namespace icv_test {

inline cgpip::Params random_params(cgpip::Rng& rng) {
  cgpip::Params p;
  p.p0 = static_cast<float>(rng.uniform(cgpip::kP0Min, cgpip::kP0Max));
  p.p1 = rng.uniform_int(cgpip::kP12Min, cgpip::kP12Max);
  p.p2 = rng.uniform_int(cgpip::kP12Min, cgpip::kP12Max);
  p.gabor_freq = rng.uniform_int(cgpip::kGaborFreqMin, cgpip::kGaborFreqMax);
  p.gabor_orient = rng.uniform_int(cgpip::kGaborOrientMin, cgpip::kGaborOrientMax);
  return p;
}

}  // namespace icv_test
