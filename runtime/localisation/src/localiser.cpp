#include "icv/localisation/localiser.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "icv/base/error.hpp"
#include "icv/base/json_reader.hpp"

namespace icv::localisation {
namespace {

namespace geo = icv::geometry;
using Json = nlohmann::json;

constexpr const char* kFormat = "icv-learn-loc model";
constexpr int kFormatVersion = 1;

Json camera_to_json(const geo::PinholeCamera& c) {
  const auto& d = c.distortion();
  return {{"w", c.width()}, {"h", c.height()}, {"fx", c.fx()}, {"fy", c.fy()}, {"cx", c.cx()},
          {"cy", c.cy()},   {"k1", d.k1},      {"k2", d.k2},   {"p1", d.p1},   {"p2", d.p2}};
}

geo::PinholeCamera camera_from_json(const icv::JsonValue& j) {
  try {
    return {j.require<int>("w", 1, 1 << 16),
            j.require<int>("h", 1, 1 << 16),
            j.require<double>("fx"),
            j.require<double>("fy"),
            j.require<double>("cx"),
            j.require<double>("cy"),
            geo::Distortion{j.require<double>("k1"), j.require<double>("k2"), j.require<double>("p1"),
                            j.require<double>("p2")}};
  } catch (const std::invalid_argument& e) {
    j.fail(e.what());
  }
}

// `why` follows the setting's name: " (geometric and hybrid localise in 3D)".
void require_columns(const std::vector<std::string>& cols, std::size_t n, const std::string& setting,
                     const std::string& why) {
  if (cols.size() != n) {
    throw icv::SettingError({icv::Setting{setting}, why + ": expected " + std::to_string(n) +
                                                        " column names, got " + std::to_string(cols.size())});
  }
}

// The kernel ridge's relevance groups (KrrOptions::input_groups): the blob centres share one
// length scale (they are one measurement, in pixels), the geometric estimate another, and every
// other input (an encoder) has its own.
std::vector<int> relevance_groups(const LocaliserSpec& spec, bool with_geometric) {
  std::vector<int> ids;
  const auto& g = spec.geometry;
  for (std::size_t i = 0; i < spec.inputs.size(); ++i) {
    const std::string& name = spec.inputs[i];
    const bool blob = std::find(g.left_px.begin(), g.left_px.end(), name) != g.left_px.end() ||
                      std::find(g.right_px.begin(), g.right_px.end(), name) != g.right_px.end();
    ids.push_back(blob ? 0 : static_cast<int>(i) + 2);
  }
  if (with_geometric) ids.insert(ids.end(), 3, 1);
  return ids;
}

bool uses_geometry(Method m) { return m == Method::geometric || m == Method::hybrid; }
bool uses_networks(const LocaliserSpec& s) {
  return s.method == Method::ann || (s.method == Method::hybrid && s.residual != Residual::krr);
}
bool uses_kernel_ridge(const LocaliserSpec& s) {
  return s.method == Method::krr || (s.method == Method::hybrid && s.residual != Residual::ann);
}

std::vector<Eigen::Index> finite_rows(const Eigen::MatrixXd& m) {
  std::vector<Eigen::Index> rows;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (m.row(r).allFinite()) rows.push_back(r);
  }
  return rows;
}

Eigen::MatrixXd pick(const Eigen::MatrixXd& m, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), m.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
  return out;
}

// Trains the spec's learners (kernel ridge and/or the network ensemble) from x to t.
void train_learners(const Eigen::MatrixXd& x, const Eigen::MatrixXd& t, const std::vector<long>& groups,
                    const LocaliserSpec& spec, bool with_geometric, std::vector<Mlp>& networks,
                    std::vector<KernelRidge>& kernel_ridge) {
  if (uses_kernel_ridge(spec)) {
    KernelRidge k;
    KrrOptions o = spec.krr;
    if (o.input_groups.empty()) o.input_groups = relevance_groups(spec, with_geometric);
    k.train(x, t, groups, o);
    kernel_ridge.push_back(std::move(k));
  }
  for (int i = 0; i < (uses_networks(spec) ? spec.ensemble : 0); ++i) {
    TrainOptions o = spec.training;
    o.seed = spec.training.seed + 7919ULL * static_cast<std::uint64_t>(i);
    Mlp net;
    net.train(x, t, groups, o);
    networks.push_back(std::move(net));
  }
}

// The learners' estimate: the ensemble's mean, the kernel ridge's, or (Residual::both) the mean of
// the two.
Eigen::MatrixXd predict_learners(const std::vector<Mlp>& networks,
                                 const std::vector<KernelRidge>& kernel_ridge, const Eigen::MatrixXd& x,
                                 Eigen::Index outputs) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(x.rows(), outputs);
  if (!networks.empty()) {
    for (const auto& net : networks) p += net.predict(x);
    p /= static_cast<double>(networks.size());
  }
  if (!kernel_ridge.empty()) {
    const Eigen::MatrixXd k = kernel_ridge.front().predict(x);
    p = networks.empty() ? k : Eigen::MatrixXd(0.5 * (p + k));
  }
  return p;
}

std::vector<long> groups_of_rows(const std::vector<long>& groups, const std::vector<Eigen::Index>& rows) {
  if (groups.empty()) return one_group_per_row(static_cast<Eigen::Index>(rows.size()));
  std::vector<long> g;
  for (Eigen::Index r : rows) g.push_back(groups[static_cast<std::size_t>(r)]);
  return g;
}

// The span of the training targets' distances from the eyes (in the root frame, target units),
// widened by 10%: where positions are expected.
std::pair<double, double> target_range(const RowRays& rays, const Eigen::MatrixXd& y, const RigidTransform& t,
                                       const std::string& source) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  const Eigen::Matrix3d back = t.rotation.transpose() / t.scale;
  for (Eigen::Index r = 0; r < y.rows(); ++r) {
    if (!rays.origin.row(r).allFinite()) continue;
    const Eigen::Vector3d root = back * (y.row(r).transpose() - t.translation);
    const double d = (root - rays.origin.row(r).transpose()).norm();
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  if (!(hi > 0.0) || !std::isfinite(lo))
    throw icv::InputError(source + ": no training row has rays in both eyes");
  return {0.9 * lo, 1.1 * hi};
}

}  // namespace

const char* to_string(Source s) {
  switch (s) {
    case Source::none:
      return "none";
    case Source::triangulated:
      return "triangulated";
    case Source::clamped:
      return "clamped";
    case Source::hybrid:
      return "hybrid";
    case Source::learned:
      return "learned";
  }
  return "?";
}

const char* to_string(Method m) {
  switch (m) {
    case Method::geometric:
      return "geometric";
    case Method::ann:
      return "ann";
    case Method::krr:
      return "krr";
    case Method::hybrid:
      return "hybrid";
  }
  return "?";
}

Method method_from_string(const std::string& name) {
  if (name == "geometric") return Method::geometric;
  if (name == "ann") return Method::ann;
  if (name == "krr") return Method::krr;
  if (name == "hybrid") return Method::hybrid;
  throw icv::SettingError(
      {icv::Setting{"method"}, " '" + name + "': expected geometric, ann, krr or hybrid"});
}

const char* to_string(Residual r) {
  switch (r) {
    case Residual::ann:
      return "ann";
    case Residual::krr:
      return "krr";
    case Residual::both:
      return "both";
  }
  return "?";
}

Residual residual_from_string(const std::string& name) {
  if (name == "ann") return Residual::ann;
  if (name == "krr") return Residual::krr;
  if (name == "both") return Residual::both;
  throw icv::SettingError({icv::Setting{"residual"}, " '" + name + "': expected ann, krr or both"});
}

Json GeometrySpec::to_json() const {
  Json j{{"head_version", head_version == geo::HeadVersion::v1 ? 1 : 2},
         {"left_px", left_px},
         {"right_px", right_px},
         {"head", head},
         {"torso", torso},
         {"target_units_per_metre", target_units_per_metre},
         {"fit_scale", fit_scale},
         {"refine", refine},
         {"correction", correction.to_json()}};
  if (working_range_m) j["working_range_m"] = {working_range_m->first, working_range_m->second};
  if (cameras) {
    j["cameras"] = {{"source", cameras->source},
                    {"left", camera_to_json(cameras->left)},
                    {"right", camera_to_json(cameras->right)}};
  }
  return j;
}

GeometrySpec GeometrySpec::from_json(const Json& j, const std::string& what) {
  return from_json(icv::JsonValue(j, what + ": geometry"));
}

GeometrySpec GeometrySpec::from_json(const icv::JsonValue& j) {
  GeometrySpec g;
  const int v = j.require<int>("head_version", 1, 2);
  g.head_version = v == 1 ? geo::HeadVersion::v1 : geo::HeadVersion::v2;
  g.left_px = j.require<std::vector<std::string>>("left_px");
  g.right_px = j.require<std::vector<std::string>>("right_px");
  g.head = j.require<std::vector<std::string>>("head");
  g.torso = j.require<std::vector<std::string>>("torso");
  g.target_units_per_metre = j.require<double>("target_units_per_metre");
  g.fit_scale = j.require<bool>("fit_scale");
  g.refine = j.optional<bool>("refine", false);
  if (const auto range = j.find("working_range_m")) {
    range->size(2, 2);
    const double lo = (*range)[0].number(), hi = (*range)[1].number();
    if (!(lo > 0.0) || !(hi >= lo) || !std::isfinite(hi))
      range->fail("expected [min, max] metres with 0 < min <= max");
    g.working_range_m = std::make_pair(lo, hi);
  }
  if (const auto correction = j.find("correction")) g.correction = GeometryCorrection::from_json(*correction);
  if (const auto c = j.find("cameras")) {
    g.cameras = geo::StereoCalibration{camera_from_json((*c)["left"]), camera_from_json((*c)["right"]),
                                       std::nullopt, c->optional<std::string>("source", "")};
  }
  return g;
}

Localiser Localiser::train(const Table& table, const LocaliserSpec& spec, const std::vector<long>& groups) {
  Localiser loc;
  loc.spec_ = spec;
  if (spec.targets.empty()) throw icv::SettingError({icv::Setting{"targets"}, ": no target columns"});
  const Eigen::MatrixXd y = table.select(spec.targets);
  Eigen::MatrixXd geometric;
  std::vector<Eigen::Index> all(static_cast<std::size_t>(table.rows()));
  for (Eigen::Index r = 0; r < table.rows(); ++r) all[static_cast<std::size_t>(r)] = r;
  std::vector<Eigen::Index> usable = all;
  if (spec.method != Method::geometric && spec.inputs.empty())
    throw icv::SettingError({icv::Setting{"inputs"}, ": no input columns"});
  if (spec.ensemble < 1) throw icv::SettingError({icv::Setting{"ensemble"}, ": at least 1 network"});
  if (uses_geometry(spec.method)) {
    require_columns(spec.targets, 3, "targets", " (geometric and hybrid localise in 3D)");
    GeometrySpec& g = loc.spec_.geometry;
    if (g.refine) loc.transform_ = refine_geometry(table, g, y);
    const RowRays rays = cast_rows(table, g);
    const std::vector<Eigen::Index> met = finite_rows(rays.point);
    if (met.size() < 3 && spec.method == Method::hybrid) {
      usable.clear();  // no frame to fit: the hybrid will be its fallback alone
    } else {
      if (met.size() < 3) {
        throw icv::SettingError(
            {table.source + ": the rays of fewer than 3 rows meet in front of the eyes, too few to fit "
                            "the transform to the targets (",
             icv::Setting{"refine"}, " also fits the vergence offset)"});
      }
      if (!g.refine) loc.transform_ = fit_rigid_trimmed(pick(rays.point, met), pick(y, met), g.fit_scale);
      const auto [lo, hi] = target_range(rays, y, loc.transform_, table.source);
      g.working_range_m = std::make_pair(lo / g.target_units_per_metre, hi / g.target_units_per_metre);
      const GeometricEstimate estimate = clamp_to_range(rays, lo, hi);
      geometric = loc.transform_.apply_rows(estimate.point);
      usable.clear();
      for (Eigen::Index r : all) {
        if (estimate.source[static_cast<std::size_t>(r)] == Source::triangulated) usable.push_back(r);
      }
    }
    loc.failures_ = table.rows() - static_cast<long>(usable.size());
  }
  if (spec.method == Method::geometric) return loc;
  const Eigen::MatrixXd x = table.select(spec.inputs);
  if (spec.method != Method::hybrid) {
    train_learners(x, y, groups_of_rows(groups, all), spec, false, loc.networks_, loc.kernel_ridge_);
    return loc;
  }
  // The fallback, for the rows whose rays do not meet within the working range: the same learner on
  // the raw inputs, from every training row.
  train_learners(x, y, groups_of_rows(groups, all), spec, false, loc.fallback_networks_,
                 loc.fallback_kernel_ridge_);
  // The residual, on the triangulated rows; with fewer than kMinResidualRows of them, none (the
  // hybrid is its fallback alone: has_residual() false).
  constexpr std::size_t kMinResidualRows = 10;
  if (usable.size() < kMinResidualRows) {
    loc.failures_ = table.rows();
    return loc;
  }
  Eigen::MatrixXd xg(x.rows(), x.cols() + 3);
  xg << x, geometric;
  train_learners(pick(xg, usable), pick(y - geometric, usable), groups_of_rows(groups, usable), spec, true,
                 loc.networks_, loc.kernel_ridge_);
  return loc;
}

Localiser::Prediction Localiser::predict_rows(const Table& table) const {
  const Eigen::Index n = table.rows(), outputs = static_cast<Eigen::Index>(spec_.targets.size());
  Prediction out{Eigen::MatrixXd::Constant(n, outputs, std::numeric_limits<double>::quiet_NaN()),
                 std::vector<Source>(static_cast<std::size_t>(n), Source::none)};
  if (!uses_geometry(spec_.method)) {
    out.values = predict_learners(networks_, kernel_ridge_, table.select(spec_.inputs), outputs);
    std::fill(out.source.begin(), out.source.end(), Source::learned);
    return out;
  }
  const GeometrySpec& g = spec_.geometry;
  if (!has_residual()) {  // a hybrid trained where too few rays met: its fallback only
    out.values =
        predict_learners(fallback_networks_, fallback_kernel_ridge_, table.select(spec_.inputs), outputs);
    std::fill(out.source.begin(), out.source.end(), Source::learned);
    return out;
  }
  const RowRays rays = cast_rows(table, g);
  GeometricEstimate estimate;
  if (g.working_range_m) {
    estimate = clamp_to_range(rays, g.working_range_m->first * g.target_units_per_metre,
                              g.working_range_m->second * g.target_units_per_metre);
  } else {  // a model written before the working range: the rows whose rays meet, as it was trained
    estimate.point = rays.point;
    for (Eigen::Index r = 0; r < n; ++r)
      estimate.source.push_back(rays.point.row(r).allFinite() ? Source::triangulated : Source::none);
  }
  const Eigen::MatrixXd geometric = transform_.apply_rows(estimate.point);
  if (spec_.method == Method::geometric) return {geometric, estimate.source};
  const Eigen::MatrixXd x = table.select(spec_.inputs);
  std::vector<Eigen::Index> triangulated, other;
  for (Eigen::Index r = 0; r < n; ++r)
    (estimate.source[static_cast<std::size_t>(r)] == Source::triangulated ? triangulated : other)
        .push_back(r);
  Eigen::MatrixXd xg(n, x.cols() + 3);
  xg << x, geometric;
  const Eigen::MatrixXd residual =
      predict_learners(networks_, kernel_ridge_, pick(xg, triangulated), outputs);
  for (std::size_t i = 0; i < triangulated.size(); ++i) {
    out.values.row(triangulated[i]) =
        geometric.row(triangulated[i]) + residual.row(static_cast<Eigen::Index>(i));
    out.source[static_cast<std::size_t>(triangulated[i])] = Source::hybrid;
  }
  if (other.empty() || (fallback_networks_.empty() && fallback_kernel_ridge_.empty())) return out;
  const Eigen::MatrixXd learned =
      predict_learners(fallback_networks_, fallback_kernel_ridge_, pick(x, other), outputs);
  for (std::size_t i = 0; i < other.size(); ++i) {
    out.values.row(other[i]) = learned.row(static_cast<Eigen::Index>(i));
    out.source[static_cast<std::size_t>(other[i])] = Source::learned;
  }
  return out;
}

Json Localiser::to_json() const {
  Json j{{"format", kFormat},      {"version", kFormatVersion}, {"method", to_string(spec_.method)},
         {"inputs", spec_.inputs}, {"targets", spec_.targets},  {"geometry", spec_.geometry.to_json()}};
  if (spec_.image_width > 0) j["image_size"] = {spec_.image_width, spec_.image_height};
  if (uses_geometry(spec_.method)) j["transform"] = transform_.to_json();
  if (spec_.method == Method::hybrid) j["residual"] = to_string(spec_.residual);
  if (!has_residual()) j["geometry_fitted"] = false;
  if (!kernel_ridge_.empty()) j["kernel_ridge"] = kernel_ridge_.front().to_json();
  if (!networks_.empty()) {
    Json nets = Json::array();
    for (const auto& net : networks_) nets.push_back(net.to_json());
    j["networks"] = nets;
  }
  if (!fallback_networks_.empty() || !fallback_kernel_ridge_.empty()) {
    Json f = Json::object();
    if (!fallback_kernel_ridge_.empty()) f["kernel_ridge"] = fallback_kernel_ridge_.front().to_json();
    if (!fallback_networks_.empty()) {
      Json nets = Json::array();
      for (const auto& net : fallback_networks_) nets.push_back(net.to_json());
      f["networks"] = nets;
    }
    j["fallback"] = f;
  }
  return j;
}

Localiser Localiser::from_json(const Json& j, const std::string& what) {
  return from_json(icv::JsonValue(j, what));
}

Localiser Localiser::from_json(const icv::JsonValue& j) {
  if (j.optional<std::string>("format", "") != kFormat)
    j.fail(std::string("not an icv-learn-loc model (no \"format\": \"") + kFormat + "\")");
  if (j.require<int>("version") != kFormatVersion)
    j["version"].fail("unsupported model version (this tool reads 1)");
  Localiser loc;
  const icv::JsonValue method = j["method"];
  try {
    loc.spec_.method = method_from_string(method.string());
  } catch (const icv::SettingError& e) {
    throw e.prefixed(method.where() + ": ");  // the model's field, in the words a tool tells settings with
  }
  loc.spec_.inputs = j.require<std::vector<std::string>>("inputs");
  loc.spec_.targets = j.require<std::vector<std::string>>("targets");
  if (const auto geometry = j.find("geometry")) loc.spec_.geometry = GeometrySpec::from_json(*geometry);
  if (uses_geometry(loc.spec_.method)) {
    if (!loc.spec_.geometry.cameras) j.fail("geometry: no cameras");
    loc.transform_ = RigidTransform::from_json(j["transform"]);
  }
  if (const auto size = j.find("image_size")) {
    size->size(2, 2);
    loc.spec_.image_width = (*size)[0].as<int>(1, 1 << 16);
    loc.spec_.image_height = (*size)[1].as<int>(1, 1 << 16);
  } else if (loc.spec_.geometry.cameras) {
    loc.spec_.image_width = loc.spec_.geometry.cameras->left.width();
    loc.spec_.image_height = loc.spec_.geometry.cameras->left.height();
  }
  if (loc.spec_.method == Method::hybrid) {
    const auto residual = j.find("residual");
    try {
      loc.spec_.residual = residual_from_string(residual ? residual->string() : std::string("ann"));
    } catch (const icv::SettingError& e) {
      if (!residual) throw;
      throw e.prefixed(residual->where() + ": ");
    }
  }
  const auto extra = loc.spec_.method == Method::hybrid ? 3 : 0;
  const auto n_in = static_cast<Eigen::Index>(loc.spec_.inputs.size()) + extra;
  const auto n_out = static_cast<Eigen::Index>(loc.spec_.targets.size());
  const bool fitted = j.optional<bool>("geometry_fitted", true);
  if (!fitted && (loc.spec_.method != Method::hybrid || !j.has("fallback")))
    j["geometry_fitted"].fail("false needs a hybrid with a \"fallback\"");
  if (fitted && uses_kernel_ridge(loc.spec_)) {
    const icv::JsonValue jk = j["kernel_ridge"];
    KernelRidge k = KernelRidge::from_json(jk);
    if (k.inputs() != n_in || k.outputs() != n_out)
      jk.fail("the kernel ridge's size does not match its inputs and targets");
    loc.kernel_ridge_.push_back(std::move(k));
  }
  if (fitted && uses_networks(loc.spec_)) {
    for (const icv::JsonValue& n : j["networks"].elements(1, 1024)) {
      Mlp net = Mlp::from_json(n);
      if (net.inputs() != n_in || net.outputs() != n_out)
        n.fail("the network's size does not match its inputs and targets");
      loc.networks_.push_back(std::move(net));
    }
    loc.spec_.ensemble = static_cast<int>(loc.networks_.size());
  }
  // The hybrid's fallback on the raw inputs (absent in models written before it).
  if (const auto f = j.find("fallback"); f && loc.spec_.method == Method::hybrid) {
    const auto n_raw = static_cast<Eigen::Index>(loc.spec_.inputs.size());
    if (uses_kernel_ridge(loc.spec_)) {
      const icv::JsonValue jk = (*f)["kernel_ridge"];
      KernelRidge k = KernelRidge::from_json(jk);
      if (k.inputs() != n_raw || k.outputs() != n_out)
        jk.fail("the fallback kernel ridge's size does not match its inputs and targets");
      loc.fallback_kernel_ridge_.push_back(std::move(k));
    }
    if (uses_networks(loc.spec_)) {
      for (const icv::JsonValue& n : (*f)["networks"].elements(1, 1024)) {
        Mlp net = Mlp::from_json(n);
        if (net.inputs() != n_raw || net.outputs() != n_out)
          n.fail("the fallback network's size does not match its inputs and targets");
        loc.fallback_networks_.push_back(std::move(net));
      }
    }
  }
  return loc;
}

CvResult cross_validate(const Table& table, const LocaliserSpec& spec, const std::vector<long>& groups,
                        const std::vector<int>& folds) {
  CvResult result{spec.method, {}, Eigen::MatrixXd(), {}};
  const Eigen::MatrixXd truth = table.select(spec.targets);
  result.predictions =
      Eigen::MatrixXd::Constant(truth.rows(), truth.cols(), std::numeric_limits<double>::quiet_NaN());
  result.sources.assign(static_cast<std::size_t>(truth.rows()), Source::none);
  int k = 0;
  for (int f : folds) k = std::max(k, f + 1);
  for (int fold = 0; fold < k; ++fold) {
    std::vector<Eigen::Index> train_rows, test_rows;
    std::vector<long> train_groups;
    for (Eigen::Index r = 0; r < table.rows(); ++r) {
      if (folds[static_cast<std::size_t>(r)] == fold) {
        test_rows.push_back(r);
      } else {
        train_rows.push_back(r);
        if (!groups.empty()) train_groups.push_back(groups[static_cast<std::size_t>(r)]);
      }
    }
    if (test_rows.empty()) continue;
    const Localiser loc = Localiser::train(table.subset(train_rows), spec, train_groups);
    const Localiser::Prediction p = loc.predict_rows(table.subset(test_rows));
    for (std::size_t i = 0; i < test_rows.size(); ++i) {
      result.predictions.row(test_rows[i]) = p.values.row(static_cast<Eigen::Index>(i));
      result.sources[static_cast<std::size_t>(test_rows[i])] = p.source[i];
    }
  }
  result.report = error_report(result.predictions, truth, spec.targets);
  return result;
}

}  // namespace icv::localisation
