// The signatures of cgpip/functions.def: for each, the images a function takes (its arity) and the
// genes it reads (GeneUse flags). A new signature needs its line here and its parameter list in
// icv/icimage/icimage.hpp (ICV_PARAMS_*) and icimage.cpp (ICV_FILL_*, ICV_ARGS_*, ICV_SECOND_*).
#pragma once

#include "cgpip/functions.hpp"

#define CGPIP_ARITY_C_P0 0
#define CGPIP_USES_C_P0 ::cgpip::kUsesP0
#define CGPIP_ARITY_U 1
#define CGPIP_USES_U ::cgpip::kUsesNone
#define CGPIP_ARITY_BIN 2
#define CGPIP_USES_BIN ::cgpip::kUsesNone
#define CGPIP_ARITY_U_P0 1
#define CGPIP_USES_U_P0 ::cgpip::kUsesP0
#define CGPIP_ARITY_U_P1 1
#define CGPIP_USES_U_P1 ::cgpip::kUsesP1
#define CGPIP_ARITY_U_P0_P1 1
#define CGPIP_USES_U_P0_P1 (::cgpip::kUsesP0 | ::cgpip::kUsesP1)
#define CGPIP_ARITY_U_P1_P2 1
#define CGPIP_USES_U_P1_P2 (::cgpip::kUsesP1 | ::cgpip::kUsesP2)
#define CGPIP_ARITY_U_GF_GO 1
#define CGPIP_USES_U_GF_GO (::cgpip::kUsesGaborFreq | ::cgpip::kUsesGaborOrient)
#define CGPIP_ARITY_U_P0_GF_GO 1
#define CGPIP_USES_U_P0_GF_GO (::cgpip::kUsesP0 | ::cgpip::kUsesGaborFreq | ::cgpip::kUsesGaborOrient)
