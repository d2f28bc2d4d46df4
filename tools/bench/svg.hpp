// Small helpers for the HTML report: escaping, number formatting and the two inline SVG charts
// (fitness curves, a genome's active graph). Inline SVG in HTML5 needs no xmlns, so the page holds
// no URL at all.
#pragma once

#include <cgpip/genome.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace icv_bench::svg {

// Escapes text for HTML, SVG and XML (JUnit), in content and in quoted attribute values alike;
// control characters other than tab, newline and return become spaces.
std::string escape(std::string_view text);

// The value with `decimals` digits after the point; "–" when it is not finite.
std::string fixed(double value, int decimals);

struct Series {
  std::string label;                              // legend text, e.g. "seed 3"
  std::vector<std::pair<double, double>> points;  // (x, y), x ascending
};

// A step chart of best-so-far values: one line a series, x from 0 to the largest x, y fixed to
// [0, 1], axes with a few ticks, and a legend. Values outside [0, 1] are clamped.
std::string line_chart(const std::vector<Series>& series, std::string_view x_label, std::string_view y_label);

// The active nodes of a genome, as decode() sees them: the channels it reads in column 0, each
// node in the column after its deepest input, and the threshold (inverted or not) at the right.
// `id` makes the SVG's internal ids unique on the page.
std::string genome_graph(const cgpip::Genome& genome, bool inverted, std::string_view id);

}  // namespace icv_bench::svg
