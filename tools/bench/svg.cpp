#include "bench/svg.hpp"

#include <algorithm>
#include <array>
#include <cgpip/channels.hpp>
#include <cgpip/functions.hpp>
#include <cmath>
#include <cstdio>

namespace icv_bench::svg {

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // Control characters other than tab, newline and return are not allowed in XML 1.0
        // (JUnit) and mean nothing in HTML.
        out += (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') ? ' ' : c;
    }
  }
  return out;
}

std::string fixed(double value, int decimals) {
  if (!std::isfinite(value)) return "–";
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, value);
  return buf.data();
}

namespace {

// A coordinate: one decimal is plenty on screen and keeps the page small.
std::string px(double v) { return fixed(v, 1); }

// Colours for the series, distinguishable on white; they repeat after eight.
constexpr std::array<const char*, 8> kPalette = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                                 "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `ticks` intervals over span.
double nice_step(double span, int ticks) {
  const double raw = span / ticks, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (raw <= m * magnitude) return m * magnitude;
  }
  return 10.0 * magnitude;
}

std::string tick_label(double v) {
  if (v >= 1e6) return fixed(v / 1e6, 1) + "M";
  if (v >= 1e4) return fixed(v / 1e3, 0) + "k";
  return fixed(v, 0);
}

}  // namespace

std::string line_chart(const std::vector<Series>& series, std::string_view x_label,
                       std::string_view y_label) {
  constexpr double kWidth = 560, kHeight = 260, kLeft = 52, kRight = 100, kTop = 14, kBottom = 40;
  constexpr double kPlotW = kWidth - kLeft - kRight, kPlotH = kHeight - kTop - kBottom;
  double x_max = 1.0;
  for (const auto& s : series) {
    for (const auto& p : s.points) x_max = std::max(x_max, p.first);
  }
  const double step = nice_step(x_max, 4);
  x_max = std::ceil(x_max / step) * step;  // end the axis on a tick
  const auto sx = [&](double x) { return kLeft + std::clamp(x / x_max, 0.0, 1.0) * kPlotW; };
  const auto sy = [&](double y) { return kTop + (1.0 - std::clamp(y, 0.0, 1.0)) * kPlotH; };

  std::string out = "<svg class=\"chart\" width=\"" + px(kWidth) + "\" height=\"" + px(kHeight) +
                    "\" viewBox=\"0 0 " + px(kWidth) + " " + px(kHeight) + "\" role=\"img\">";
  // Grid and y ticks.
  for (int i = 0; i <= 4; ++i) {
    const double y = sy(i / 4.0);
    out += "<line x1=\"" + px(kLeft) + "\" y1=\"" + px(y) + "\" x2=\"" + px(kLeft + kPlotW) + "\" y2=\"" +
           px(y) + "\" class=\"grid\"/><text x=\"" + px(kLeft - 6) + "\" y=\"" + px(y + 4) +
           "\" text-anchor=\"end\">" + fixed(i / 4.0, 2) + "</text>";
  }
  for (double x = 0; x <= x_max + step / 2; x += step) {
    out += "<line x1=\"" + px(sx(x)) + "\" y1=\"" + px(kTop + kPlotH) + "\" x2=\"" + px(sx(x)) + "\" y2=\"" +
           px(kTop + kPlotH + 4) + "\" class=\"axis\"/><text x=\"" + px(sx(x)) + "\" y=\"" +
           px(kTop + kPlotH + 16) + "\" text-anchor=\"middle\">" + tick_label(x) + "</text>";
  }
  out += "<rect x=\"" + px(kLeft) + "\" y=\"" + px(kTop) + "\" width=\"" + px(kPlotW) + "\" height=\"" +
         px(kPlotH) + "\" class=\"frame\"/>";
  out += "<text x=\"" + px(kLeft + kPlotW / 2) + "\" y=\"" + px(kHeight - 6) + "\" text-anchor=\"middle\">" +
         escape(x_label) + "</text>";
  out += "<text transform=\"translate(12 " + px(kTop + kPlotH / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + escape(y_label) + "</text>";

  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    const std::string colour = kPalette[i % kPalette.size()];
    if (!s.points.empty()) {
      // Best-so-far holds until the next synchronisation: draw steps, not slopes.
      std::string pts;
      for (std::size_t k = 0; k < s.points.size(); ++k) {
        const auto [x, y] = s.points[k];
        if (k > 0) pts += px(sx(x)) + "," + px(sy(s.points[k - 1].second)) + " ";
        pts += px(sx(x)) + "," + px(sy(y)) + " ";
      }
      const auto [lx, ly] = s.points.back();
      out += "<polyline class=\"series\" fill=\"none\" stroke=\"" + colour + "\" points=\"" + pts + "\"/>";
      out += "<circle cx=\"" + px(sx(lx)) + "\" cy=\"" + px(sy(ly)) + "\" r=\"3\" fill=\"" + colour + "\"/>";
    }
    const double ly = kTop + 10 + 16.0 * static_cast<double>(i);
    out += "<rect x=\"" + px(kLeft + kPlotW + 12) + "\" y=\"" + px(ly - 8) +
           "\" width=\"14\" height=\"4\" fill=\"" + colour + "\"/><text x=\"" + px(kLeft + kPlotW + 30) +
           "\" y=\"" + px(ly - 3) + "\">" + escape(s.label) + "</text>";
  }
  return out + "</svg>";
}

namespace {

// The genes a function reads, shortly: what distinguishes two boxes of the same function.
std::string params_text(std::uint8_t uses, const cgpip::Params& p) {
  std::string out;
  const auto add = [&](const std::string& part) { out += (out.empty() ? "" : " ") + part; };
  if (uses & cgpip::kUsesP0) add("p0=" + fixed(p.p0, 1));
  if (uses & cgpip::kUsesP1) add("p1=" + std::to_string(p.p1));
  if (uses & cgpip::kUsesP2) add("p2=" + std::to_string(p.p2));
  if (uses & cgpip::kUsesGaborFreq) add("f=" + std::to_string(p.gabor_freq));
  if (uses & cgpip::kUsesGaborOrient) add("θ=" + std::to_string(p.gabor_orient) + "π/8");
  return out;
}

struct Vertex {
  std::string title, detail, tooltip, css;
  std::vector<int> inputs;  // vertex indices
  int column = 0, row = 0;
};

// The graph's boxes: the channels read (column 0), the active nodes (each one column right of its
// rightmost input) and the output, with their edges.
std::vector<Vertex> graph_vertices(const cgpip::Genome& genome, bool inverted) {
  const cgpip::Phenotype ph = cgpip::decode(genome);
  const auto table = cgpip::function_table();
  std::vector<Vertex> vs;

  // The channels read, in channel order, so column 0 always reads grey, R, G, B, H, S, V downwards.
  std::array<bool, cgpip::kNumChannels> used{};
  const auto reads = [&](int slot) {
    if (slot >= 0 && slot < cgpip::kNumChannels) used[static_cast<std::size_t>(slot)] = true;
  };
  for (const auto& s : ph.steps) {
    const auto& spec = table[static_cast<std::size_t>(s.function)];
    if (spec.input_move != cgpip::InputMove::kNone) reads(s.channel);
    if (spec.input_move == cgpip::InputMove::kNone && spec.arity >= 1) reads(s.src0);
    if (spec.input_move == cgpip::InputMove::kNone && spec.arity >= 2) reads(s.src1);
  }
  reads(ph.output_slot);
  std::array<int, cgpip::kNumChannels> channel_vertex{};
  channel_vertex.fill(-1);
  for (int c = 0; c < cgpip::kNumChannels; ++c) {
    if (!used[static_cast<std::size_t>(c)]) continue;
    channel_vertex[static_cast<std::size_t>(c)] = static_cast<int>(vs.size());
    vs.push_back(
        {std::string(cgpip::kChannelNames[static_cast<std::size_t>(c)]), "", "input channel", "channel", {}});
  }
  std::vector<int> step_vertex;
  const auto slot_vertex = [&](int slot) {
    if (slot >= 0 && slot < cgpip::kNumChannels) return channel_vertex[static_cast<std::size_t>(slot)];
    const int j = slot - cgpip::kNumChannels;
    return j >= 0 && j < static_cast<int>(step_vertex.size()) ? step_vertex[static_cast<std::size_t>(j)] : -1;
  };
  const auto place = [&](Vertex v) {
    std::erase(v.inputs, -1);
    for (const int in : v.inputs) v.column = std::max(v.column, vs[static_cast<std::size_t>(in)].column + 1);
    v.column = std::max(v.column, 1);
    vs.push_back(std::move(v));
    return static_cast<int>(vs.size()) - 1;
  };
  for (const auto& s : ph.steps) {
    const auto& spec = table[static_cast<std::size_t>(s.function)];
    Vertex v{std::string(spec.name),
             params_text(spec.uses, s.params),
             "node " + std::to_string(s.node) + ": " + std::string(spec.doc),
             "node",
             {}};
    if (spec.input_move != cgpip::InputMove::kNone) {
      v.inputs = {slot_vertex(s.channel)};  // the input pointer resolved to a fixed channel
    } else {
      if (spec.arity >= 1) v.inputs.push_back(slot_vertex(s.src0));
      if (spec.arity >= 2) v.inputs.push_back(slot_vertex(s.src1));
    }
    step_vertex.push_back(place(std::move(v)));
  }
  place({inverted ? "≤ " + fixed(ph.threshold, 1) : "> " + fixed(ph.threshold, 1),
         inverted ? "output (inverted)" : "output",
         "object where the output node is " + std::string(inverted ? "at or below" : "above") +
             " the threshold",
         "output",
         {slot_vertex(ph.output_slot)}});
  return vs;
}

}  // namespace

std::string genome_graph(const cgpip::Genome& genome, bool inverted, std::string_view id) {
  std::vector<Vertex> vs = graph_vertices(genome, inverted);
  // Rows: in order of appearance within each column.
  std::vector<int> rows;
  for (auto& v : vs) {
    if (static_cast<int>(rows.size()) <= v.column) rows.resize(static_cast<std::size_t>(v.column) + 1, 0);
    v.row = rows[static_cast<std::size_t>(v.column)]++;
  }
  constexpr double kBoxW = 132, kBoxH = 36, kColW = 172, kRowH = 50, kMargin = 8;
  const double width = kMargin * 2 + kColW * static_cast<double>(rows.size() - 1) + kBoxW;
  const double height = kMargin * 2 + kRowH * (*std::max_element(rows.begin(), rows.end()) - 1) + kBoxH;
  const auto bx = [&](const Vertex& v) { return kMargin + kColW * v.column; };
  const auto by = [&](const Vertex& v) { return kMargin + kRowH * v.row; };
  const std::string arrow = std::string(id) + "-arrow";

  std::string out = "<svg class=\"graph\" width=\"" + px(width) + "\" height=\"" + px(height) +
                    "\" viewBox=\"0 0 " + px(width) + " " + px(height) +
                    "\" role=\"img\"><defs><marker id=\"" + escape(arrow) +
                    "\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" markerWidth=\"7\" markerHeight=\"7\" "
                    "orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#555\"/></marker></defs>";
  for (const auto& v : vs) {
    for (std::size_t k = 0; k < v.inputs.size(); ++k) {
      const Vertex& from = vs[static_cast<std::size_t>(v.inputs[k])];
      const double x1 = bx(from) + kBoxW, y1 = by(from) + kBoxH / 2, x2 = bx(v);
      const double y2 = by(v) + (v.inputs.size() == 1 ? kBoxH / 2 : 10.0 + 16.0 * static_cast<double>(k));
      out += "<path class=\"edge" + std::string(k == 1 ? " second" : "") + "\" d=\"M" + px(x1) + "," +
             px(y1) + " C" + px(x1 + 30) + "," + px(y1) + " " + px(x2 - 30) + "," + px(y2) + " " + px(x2) +
             "," + px(y2) + "\" marker-end=\"url(#" + escape(arrow) + ")\"/>";
    }
  }
  for (const auto& v : vs) {
    const double x = bx(v), y = by(v), cx = x + kBoxW / 2;
    out += "<g class=\"" + v.css + "\"><title>" + escape(v.tooltip) + "</title><rect x=\"" + px(x) +
           "\" y=\"" + px(y) + "\" width=\"" + px(kBoxW) + "\" height=\"" + px(kBoxH) + "\" rx=\"4\"/>";
    out += "<text x=\"" + px(cx) + "\" y=\"" + px(v.detail.empty() ? y + 22 : y + 15) +
           "\" text-anchor=\"middle\" class=\"fn\">" + escape(v.title) + "</text>";
    if (!v.detail.empty()) {
      out += "<text x=\"" + px(cx) + "\" y=\"" + px(y + 29) + "\" text-anchor=\"middle\" class=\"params\">" +
             escape(v.detail) + "</text>";
    }
    out += "</g>";
  }
  return out + "</svg>";
}

}  // namespace icv_bench::svg
