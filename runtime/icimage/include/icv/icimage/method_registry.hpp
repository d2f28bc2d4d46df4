// Introspection of the icImage methods: which function of the table each one implements and how
// to call it from a gene set. The code emitter and the tests use it to check that every function
// of cgpip::function_table() with a kernel has its method, with the table's name and genes.
#pragma once

#include <span>
#include <string_view>

#include "cgpip/functions.hpp"
#include "icv/icimage/icimage.hpp"

namespace icv {

struct MethodEntry {
  std::string_view function;  // the table's name, e.g. "ABSDIFF"
  std::string_view method;    // the icImage method, e.g. "absdiff"
  int arity;                  // 0 (constant), 1 or 2
  std::uint8_t uses;          // the genes the method takes (cgpip::GeneUse flags)
  // Calls the method on `a` (and `b` for arity 2) with the genes of `p` it takes.
  icImage (*invoke)(const icImage& a, const icImage& b, const cgpip::Params& p);
};

// Every icImage method, in the order of cgpip/functions.def.
std::span<const MethodEntry> method_registry();

// The entry for a function name, or nullptr.
const MethodEntry* find_method(std::string_view function);

}  // namespace icv
