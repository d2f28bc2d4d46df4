// icv-learn-loc: learned 3D localisation from blob centres in both eyes and the robot's encoders
// (geometric triangulation + fitted transform, a feed-forward network, or both), with grouped
// cross-validation.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/cli.hpp"
#include "icv/geometry/calibration.hpp"
#include "icv/localisation/csv.hpp"
#include "icv/localisation/localiser.hpp"

namespace loc = icv::localisation;
namespace geo = icv::geometry;

namespace {

// The flags of train and compare.
struct Flags {
  std::string data, inputs, targets, group, method = "ann", methods = "geometric,ann,hybrid", out,
                                            predictions;
  int cv = 0, ensemble = 1;
  bool json = false;
  std::string hidden = "32,32", activation = "tanh";
  loc::TrainOptions training;
  unsigned long long seed = 1;
  std::string calibration, left_section = geo::kLeftCameraSection, right_section = geo::kRightCameraSection;
  std::string image_size = "640x480", target_unit = "mm";
  int head_version = 1;
  std::string left_px = "img1_cx_px,img1_cy_px", right_px = "img2_cx_px,img2_cy_px";
  std::string head =
      "head0_neck_pitch_deg,head1_neck_roll_deg,head2_neck_yaw_deg,head3_eyes_tilt_deg,head4_eyes_version_"
      "deg,"
      "head5_eyes_vergence_deg";
  std::string torso = "torso0_yaw_deg,torso1_roll_deg,torso2_pitch_deg";
  bool no_scale = false, refine = false;
  std::string residual = "ann";
  std::string krr_length_scales = "0.25,0.35,0.5,0.7,1,1.4", krr_ridges = "0.001,0.01,0.03,0.1,0.3";
  int krr_folds = 5;
  std::string krr_loss = "huber";
  std::string krr_kernel = "iso";
};

// A method as named on the command line: "hybrid+krr" is the hybrid with that residual learner.
struct MethodName {
  loc::Method method;
  loc::Residual residual;
  std::string label;
};

MethodName parse_method(const std::string& name, const std::string& default_residual) {
  const auto plus = name.find('+');
  const loc::Method m = loc::method_from_string(name.substr(0, plus));
  if (plus != std::string::npos && m != loc::Method::hybrid)
    throw cgpip::InputError("--method '" + name + "': only hybrid takes a residual learner (hybrid+krr)");
  const loc::Residual r =
      loc::residual_from_string(plus == std::string::npos ? default_residual : name.substr(plus + 1));
  std::string label = loc::to_string(m);
  if (m == loc::Method::hybrid && r != loc::Residual::ann) label += std::string("+") + loc::to_string(r);
  return {m, r, label};
}

std::vector<double> parse_numbers(const std::string& list, const std::string& flag) {
  std::vector<double> out;
  for (const auto& v : loc::split_names(list, flag)) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || !(x > 0.0) || !std::isfinite(x))
      throw cgpip::InputError(flag + " '" + list + "': expected positive numbers such as 0.5,1");
    out.push_back(x);
  }
  return out;
}

void add_common(CLI::App* app, Flags& f) {
  app->add_option("--data", f.data, "Training rows (CSV with a header)")->required();
  app->add_option("--inputs", f.inputs, "Network input columns, comma-separated (ann, hybrid)");
  app->add_option("--targets", f.targets, "Target columns, comma-separated")->required();
  app->add_option("--group", f.group,
                  "Column(s) whose equal values form a group (a target position), e.g. COL or COLX,COLY");
  app->add_option("--cv", f.cv, "K-fold cross-validation, grouped by --group");
  app->add_flag("--json", f.json, "Print the cross-validation figures as JSON");
  app->add_option("--predictions", f.predictions,
                  "With --cv: write the out-of-fold predictions (CSV: row, fold, group number, then "
                  "METHOD.TARGET columns)");
  app->add_option("--hidden", f.hidden, "Hidden layer sizes, e.g. 32,32")->capture_default_str();
  app->add_option("--activation", f.activation, "tanh or relu")->capture_default_str();
  app->add_option("--l2", f.training.l2, "L2 weight decay")->capture_default_str();
  app->add_option("--learning-rate", f.training.learning_rate, "Adam's step size")->capture_default_str();
  app->add_option("--epochs", f.training.epochs, "Maximum epochs")->capture_default_str();
  app->add_option("--batch", f.training.batch, "Mini-batch size (0: full batch)")->capture_default_str();
  app->add_option("--validation", f.training.validation_share, "Share held out for early stopping (0: none)")
      ->capture_default_str();
  app->add_option("--patience", f.training.patience, "Epochs without improvement before stopping")
      ->capture_default_str();
  app->add_option("--ensemble", f.ensemble, "Networks (seeds) averaged")->capture_default_str();
  app->add_option("--seed", f.seed, "Seed of the folds, the split and the weights")->capture_default_str();
  app->add_option("--calibration", f.calibration, "icubEyes.ini (geometric, hybrid)");
  app->add_option("--left-section", f.left_section, "Its left camera section")->capture_default_str();
  app->add_option("--right-section", f.right_section, "Its right camera section")->capture_default_str();
  app->add_option("--image-size", f.image_size,
                  "Resolution of the blob centres; the cameras are scaled to it")
      ->capture_default_str();
  app->add_option("--head-version", f.head_version, "iCub head version, 1 or 2")->capture_default_str();
  app->add_option("--left-px", f.left_px, "Left-eye blob centre columns X,Y")->capture_default_str();
  app->add_option("--right-px", f.right_px, "Right-eye blob centre columns X,Y")->capture_default_str();
  app->add_option("--head", f.head, "The 6 head encoder columns (degrees)")->capture_default_str();
  app->add_option("--torso", f.torso, "The 3 torso encoder columns: yaw, roll, pitch (degrees)")
      ->capture_default_str();
  app->add_option("--target-unit", f.target_unit, "Unit of the targets: mm or m")->capture_default_str();
  app->add_flag("--no-scale", f.no_scale,
                "Fit a rigid transform (no scale) from the root frame to the targets");
  app->add_flag("--refine", f.refine, "Geometric, hybrid: also fit encoder offsets and eye misalignment");
  app->add_option("--residual", f.residual, "Hybrid: residual learner, ann, krr or both (their mean)")
      ->capture_default_str();
  app->add_option("--krr-length-scales", f.krr_length_scales,
                  "Kernel ridge: RBF length scales tried (normalised inputs), chosen by inner grouped CV")
      ->capture_default_str();
  app->add_option("--krr-ridges", f.krr_ridges, "Kernel ridge: ridges tried, chosen by inner grouped CV")
      ->capture_default_str();
  app->add_option("--krr-folds", f.krr_folds, "Kernel ridge: inner cross-validation folds")
      ->capture_default_str();
  app->add_option("--krr-loss", f.krr_loss, "Kernel ridge: loss of the final fit, huber or squared")
      ->capture_default_str();
  app->add_option("--krr-kernel", f.krr_kernel,
                  "Kernel ridge: iso (one length scale) or ard (one per input group, by inner grouped CV)")
      ->capture_default_str();
}

// The kernel ridge's flags.
void krr_options(const Flags& f, loc::KrrOptions& krr) {
  krr.length_scales = parse_numbers(f.krr_length_scales, "--krr-length-scales");
  krr.ridges = parse_numbers(f.krr_ridges, "--krr-ridges");
  if (f.krr_folds < 2) throw cgpip::InputError("--krr-folds: at least 2");
  krr.inner_folds = f.krr_folds;
  if (f.krr_loss != "huber" && f.krr_loss != "squared")
    throw cgpip::InputError("--krr-loss '" + f.krr_loss + "': expected huber or squared");
  krr.huber = f.krr_loss == "huber";
  krr.seed = f.seed;
  krr.kernel = loc::krr_kernel_from_string(f.krr_kernel);
}

loc::LocaliserSpec make_spec(const Flags& f, const MethodName& name) {
  const loc::Method method = name.method;
  loc::LocaliserSpec s;
  s.method = method;
  s.residual = name.residual;
  krr_options(f, s.krr);
  if (!f.inputs.empty()) s.inputs = loc::split_names(f.inputs, "--inputs");
  s.targets = loc::split_names(f.targets, "--targets");
  s.training.hidden.clear();
  for (const auto& h : loc::split_names(f.hidden, "--hidden")) {
    try {
      s.training.hidden.push_back(std::stoi(h));
    } catch (const std::exception&) {
      throw cgpip::InputError("--hidden '" + f.hidden + "': expected layer sizes such as 32,32");
    }
  }
  const auto hidden = s.training.hidden;
  s.training = f.training;
  s.training.hidden = hidden;
  s.training.activation = loc::activation_from_string(f.activation);
  s.training.seed = f.seed;
  s.ensemble = f.ensemble;
  if (method != loc::Method::geometric && s.inputs.empty()) {
    throw cgpip::InputError("--inputs: give the network's input columns (method " +
                            std::string(loc::to_string(method)) + ")");
  }
  int w = 0, h = 0;
  char x = 0;
  std::istringstream size(f.image_size);
  if (!(size >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0) {
    throw cgpip::InputError("--image-size '" + f.image_size + "': expected WIDTHxHEIGHT, e.g. 640x480");
  }
  s.image_width = w;
  s.image_height = h;
  auto& g = s.geometry;
  g.left_px = loc::split_names(f.left_px, "--left-px");
  g.right_px = loc::split_names(f.right_px, "--right-px");
  g.head = loc::split_names(f.head, "--head");
  g.torso = loc::split_names(f.torso, "--torso");
  if (f.target_unit != "mm" && f.target_unit != "m")
    throw cgpip::InputError("--target-unit: expected mm or m");
  g.target_units_per_metre = f.target_unit == "mm" ? 1000.0 : 1.0;
  if (method == loc::Method::ann || method == loc::Method::krr) return s;
  if (f.calibration.empty())
    throw cgpip::InputError("--calibration: needed by the " + std::string(loc::to_string(method)) +
                            " method");
  if (f.head_version != 1 && f.head_version != 2) throw cgpip::InputError("--head-version: expected 1 or 2");
  g.cameras = geo::read_icub_eyes_ini(f.calibration, f.left_section, f.right_section).scaled_to(w, h);
  g.head_version = f.head_version == 1 ? geo::HeadVersion::v1 : geo::HeadVersion::v2;
  g.fit_scale = !f.no_scale;
  g.refine = f.refine;
  return s;
}

std::vector<long> groups_of(const loc::Table& t, const Flags& f) {
  if (f.group.empty()) return {};
  return loc::group_ids(t.select(loc::split_names(f.group, "--group")));
}

// Runs cross-validation for each method on the same folds and prints the figures.
// The out-of-fold predictions: which row, its fold and group, then each method's targets.
void write_predictions(const std::string& file, const loc::Table& table, const std::vector<int>& folds,
                       const std::vector<long>& groups, const std::vector<std::string>& names,
                       const std::vector<Eigen::MatrixXd>& predicted) {
  Eigen::Index cols = 3;
  for (const auto& p : predicted) cols += p.cols();
  Eigen::MatrixXd out(static_cast<Eigen::Index>(table.rows()), cols);
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    const auto i = static_cast<std::size_t>(r);
    out(r, 0) = static_cast<double>(r);
    out(r, 1) = folds[i];
    out(r, 2) = groups.empty() ? static_cast<double>(r) : static_cast<double>(groups[i]);
  }
  Eigen::Index at = 3;
  for (const auto& p : predicted) {
    out.middleCols(at, p.cols()) = p;
    at += p.cols();
  }
  cgpip::write_file_atomically(file, loc::to_csv(names, out));
}

int run_cv(const Flags& f, const std::vector<MethodName>& methods) {
  if (!f.predictions.empty()) icv_tools::require_writable_file(f.predictions, "--predictions");
  const loc::Table table = loc::read_csv(f.data);
  const auto groups = groups_of(table, f);
  const auto folds =
      loc::grouped_folds(groups.empty() ? loc::one_group_per_row(table.rows()) : groups, f.cv, f.seed);
  nlohmann::json results = nlohmann::json::object();
  std::ostringstream text;
  text << std::fixed << std::setprecision(1);
  text << f.cv << "-fold cross-validation of " << f.data << " (" << table.rows() << " rows"
       << (f.group.empty() ? ", one group a row" : ", grouped by " + f.group) << ", seed " << f.seed << ")\n";
  text << "mean / median / p90 absolute error, in the targets' unit\n";
  // Out-of-fold predictions: which row, its fold and group, then each method's targets.
  std::vector<std::string> names{"row", "fold", "group"};
  std::vector<Eigen::MatrixXd> predicted;
  for (const auto& method : methods) {
    const loc::LocaliserSpec spec = make_spec(f, method);
    const loc::CvResult r = loc::cross_validate(table, spec, groups, folds);
    results[method.label] = r.report.to_json();
    std::map<std::string, long> sources;
    for (const auto s : r.sources) ++sources[loc::to_string(s)];
    results[method.label]["sources"] = sources;
    for (const auto& t : spec.targets) names.push_back(method.label + "." + t);
    predicted.push_back(r.predictions);
    for (const auto& a : r.report.axes) {
      text << std::left << std::setw(11) << method.label << " " << std::setw(24) << a.name << std::right
           << std::setw(9) << a.mean << std::setw(9) << a.median << std::setw(9) << a.p90 << "\n";
    }
    const long all = r.report.rows + r.report.missing;
    text << std::left << std::setw(11) << method.label << " coverage " << std::setprecision(1)
         << (all > 0 ? 100.0 * static_cast<double>(r.report.rows) / static_cast<double>(all) : 0.0) << "% ("
         << r.report.rows << " of " << all << " rows;";
    for (const auto& [source, count] : sources) text << " " << source << " " << count;
    text << ")\n";
  }
  if (!f.predictions.empty()) write_predictions(f.predictions, table, folds, groups, names, predicted);
  if (f.json) {
    std::cout << nlohmann::json{{"data", f.data}, {"folds", f.cv},        {"group", f.group},
                                {"seed", f.seed}, {"rows", table.rows()}, {"methods", results}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << text.str();
  }
  return icv_tools::kExitOk;
}

int run_train(const Flags& f) {
  const MethodName method = parse_method(f.method, f.residual);
  if (f.cv == 0 && f.out.empty()) throw cgpip::InputError("--out: give the model file (or --cv K)");
  if (f.cv == 0 && !f.predictions.empty())
    throw cgpip::InputError("--predictions: out-of-fold predictions need --cv K");
  if (!f.out.empty()) icv_tools::require_writable_file(f.out, "--out");
  if (f.cv != 0) run_cv(f, {method});
  if (f.out.empty()) return icv_tools::kExitOk;
  const loc::Table table = loc::read_csv(f.data);
  const loc::Localiser model = loc::Localiser::train(table, make_spec(f, method), groups_of(table, f));
  nlohmann::json j = model.to_json();
  j["trained_on"] = {
      {"data", f.data}, {"rows", table.rows()}, {"seed", f.seed}, {"time", cgpip::utc_timestamp()}};
  cgpip::write_file_atomically(f.out, j.dump(1) + "\n");
  if (!model.has_residual()) {
    std::cerr << "icv-learn-loc: the rays of fewer than 10 training rows meet within the working range: the "
                 "hybrid is its learned fallback alone (--refine fits the vergence offset)\n";
  } else if (model.triangulation_failures() > 0) {
    std::cerr << "icv-learn-loc: the rays of " << model.triangulation_failures() << " of " << table.rows()
              << " training rows do not meet within the working range; "
              << (method.method == loc::Method::hybrid
                      ? "the residual was fitted without them, and such rows get the learned fallback\n"
                      : "they are placed at the range clamped into it\n");
  }
  return icv_tools::kExitOk;
}

int run_predict(const std::string& model_file, const std::string& data, const std::string& out) {
  icv_tools::require_writable_file(out, "--out");
  const loc::Localiser model =
      loc::Localiser::from_json(cgpip::read_json_file(model_file, "--model"), model_file);
  const loc::Table table = loc::read_csv(data);
  const loc::Localiser::Prediction p = model.predict_rows(table);
  // The targets, then where each row's position came from (triangulated, clamped, hybrid, learned).
  std::vector<std::string> names = model.spec().targets;
  names.push_back("source");
  std::ostringstream csv;
  csv << std::setprecision(17);
  for (std::size_t c = 0; c < names.size(); ++c) csv << (c ? "," : "") << names[c];
  csv << "\n";
  long missing = 0;
  for (Eigen::Index r = 0; r < p.values.rows(); ++r) {
    for (Eigen::Index c = 0; c < p.values.cols(); ++c) csv << p.values(r, c) << ",";
    csv << loc::to_string(p.source[static_cast<std::size_t>(r)]) << "\n";
    missing += p.values.row(r).allFinite() ? 0 : 1;
  }
  cgpip::write_file_atomically(out, csv.str());
  if (missing > 0) std::cerr << "icv-learn-loc: " << missing << " rows without a position (nan)\n";
  return icv_tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Learned 3D localisation from blob centres in both eyes and the robot's encoders."};
  app.require_subcommand(1);
  Flags train_flags, compare_flags;
  CLI::App* train = app.add_subcommand("train", "Train a localiser (and/or cross-validate it with --cv K)");
  add_common(train, train_flags);
  train
      ->add_option("--method", train_flags.method,
                   "ann, krr, hybrid (or hybrid+krr, hybrid+both) or geometric")
      ->capture_default_str();
  train->add_option("--out", train_flags.out, "The model (JSON); optional with --cv");
  CLI::App* compare = app.add_subcommand("compare", "Cross-validate several methods on the same folds");
  add_common(compare, compare_flags);
  compare_flags.cv = 5;
  compare->get_option("--cv")->capture_default_str();
  compare
      ->add_option("--methods", compare_flags.methods, "Methods to compare (hybrid+krr: with that residual)")
      ->capture_default_str();
  std::string model_file, pred_data, pred_out;
  CLI::App* predict = app.add_subcommand("predict", "Predict the targets of every row");
  predict->add_option("--model", model_file, "A model from train --out")->required();
  predict->add_option("--data", pred_data, "Rows (CSV with a header)")->required();
  predict->add_option("--out", pred_out, "Predictions (CSV, header = the target names)")->required();

  return icv_tools::run_tool("icv-learn-loc", app, argc, argv, [&]() -> int {
    if (*train) return run_train(train_flags);
    if (*predict) return run_predict(model_file, pred_data, pred_out);
    if (compare_flags.cv < 2) throw cgpip::InputError("--cv: compare needs at least 2 folds");
    std::vector<MethodName> methods;
    for (const auto& m : loc::split_names(compare_flags.methods, "--methods")) {
      methods.push_back(parse_method(m, compare_flags.residual));
    }
    return run_cv(compare_flags, methods);
  });
}
