// cgpip-emit: write a genome as a readable, exact C++ filter class (or a Graphviz graph).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cgpip/evaluate.hpp"
#include "common/cli.hpp"
#include "icv/codegen/emit.hpp"

namespace fs = std::filesystem;

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Renders DOT to SVG with Graphviz when it is installed; returns false when it is not.
bool render_svg(const fs::path& dot_file, const fs::path& svg_file) {
  if (std::system("command -v dot >/dev/null 2>&1") != 0) return false;
  const fs::path tmp = svg_file.string() + ".tmp-" + std::to_string(::getpid());
  const std::string cmd = "dot -Tsvg " + shell_quote(dot_file.string()) + " -o " + shell_quote(tmp.string());
  if (std::system(cmd.c_str()) != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("dot failed to render '" + dot_file.string() + "'");
  }
  std::error_code ec;
  fs::rename(tmp, svg_file, ec);
  if (ec) throw cgpip::InputError("'" + svg_file.string() + "': cannot be written (" + ec.message() + ")");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write an evolved genome as C++ (a class deriving from icv::icFilter) or Graphviz."};
  std::string genome_file, name, out_dir, lang = "cpp";
  bool standalone = false;
  app.add_option("genome", genome_file, "The genome (JSON, from cgpip-evolve or cgpip-prune)")->required();
  app.add_option("--name", name, "The class name (a C++ identifier); files are NAME.hpp / NAME.cpp")
      ->required();
  app.add_option("--out", out_dir, "The folder to write into (created when its parent exists)")->required();
  app.add_option("--lang", lang, "cpp (default) or dot")->check(CLI::IsMember({"cpp", "dot"}));
  app.add_flag("--standalone", standalone,
               "Also write NAME_main.cpp: a program NAME INPUT_IMAGE OUTPUT_MASK (cpp only)");

  return icv_tools::run_tool("cgpip-emit", app, argc, argv, [&]() -> int {
    if (!icv::codegen::is_valid_class_name(name)) {
      throw cgpip::InputError(
          "--name '" + name +
          "': not a usable C++ class name (an identifier, not a keyword or reserved name)");
    }
    if (standalone && lang != "cpp") throw cgpip::InputError("--standalone needs --lang cpp");
    const cgpip::LoadedGenome genome = cgpip::load_genome(genome_file);
    const nlohmann::json document = cgpip::read_json_file(genome_file);
    // Everything is generated before anything is written.
    std::vector<std::pair<fs::path, std::string>> files;
    const fs::path dir(out_dir);
    if (lang == "cpp") {
      const auto code = icv::codegen::emit_cpp(genome, document, name,
                                               fs::path(genome_file).filename().string(), standalone);
      files.emplace_back(dir / (name + ".hpp"), code.header);
      files.emplace_back(dir / (name + ".cpp"), code.source);
      if (standalone) files.emplace_back(dir / (name + "_main.cpp"), code.main);
    } else {
      files.emplace_back(dir / (name + ".dot"), icv::codegen::emit_dot(genome, name));
    }
    icv_tools::require_writable_dir(out_dir, "--out");
    for (const auto& [file, text] : files) cgpip::write_file_atomically(file, text);
    for (const auto& f : files) std::cerr << "cgpip-emit: wrote " << f.first.string() << "\n";
    if (lang == "dot") {
      const fs::path svg = dir / (name + ".svg");
      if (render_svg(files.front().first, svg)) {
        std::cerr << "cgpip-emit: wrote " << svg.string() << "\n";
      } else {
        std::cerr << "cgpip-emit: Graphviz 'dot' is not installed; render with: dot -Tsvg "
                  << files.front().first.string() << " -o " << svg.string() << "\n";
      }
    }
    return icv_tools::kExitOk;
  });
}
