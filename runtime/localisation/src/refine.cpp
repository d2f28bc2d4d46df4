#include "icv/localisation/refine.hpp"

#include "icv/base/json_reader.hpp"

namespace icv::localisation {

Eigen::Matrix<double, GeometryCorrection::kParameters, 1> GeometryCorrection::vector() const {
  Eigen::Matrix<double, kParameters, 1> v;
  v << encoder_offsets_deg, left_rotation_deg, right_rotation_deg, focal_change_percent, k1_change_hundredths,
      encoder_gain_percent;
  return v;
}

GeometryCorrection GeometryCorrection::from_vector(const Eigen::Matrix<double, kParameters, 1>& v) {
  GeometryCorrection c;
  c.encoder_offsets_deg = v.head<9>();
  c.left_rotation_deg = v.segment<3>(9);
  c.right_rotation_deg = v.segment<3>(12);
  c.focal_change_percent = v.segment<2>(15);
  c.k1_change_hundredths = v.segment<2>(17);
  c.encoder_gain_percent = v.segment<9>(19);
  return c;
}

nlohmann::json GeometryCorrection::to_json() const {
  auto vec = [](const auto& m) { return std::vector<double>(m.data(), m.data() + m.size()); };
  return {{"encoder_offsets_deg", vec(encoder_offsets_deg)},
          {"left_rotation_deg", vec(left_rotation_deg)},
          {"right_rotation_deg", vec(right_rotation_deg)},
          {"focal_change_percent", vec(focal_change_percent)},
          {"k1_change_hundredths", vec(k1_change_hundredths)},
          {"encoder_gain_percent", vec(encoder_gain_percent)}};
}

GeometryCorrection GeometryCorrection::from_json(const nlohmann::json& j, const std::string& what) {
  return from_json(icv::JsonValue(j, what));
}

GeometryCorrection GeometryCorrection::from_json(const icv::JsonValue& j) {
  // An absent optional vector is zeros; a present one must have its length.
  const auto numbers = [&](const char* key, std::size_t n, bool required) {
    std::vector<double> v(n, 0.0);
    const auto field = j.find(key);
    if (!field) {
      if (required) j[key];  // throws "missing field"
      return v;
    }
    const auto elements = field->elements(n, n);
    for (std::size_t i = 0; i < n; ++i) v[i] = elements[i].number();
    return v;
  };
  GeometryCorrection c;
  const auto e = numbers("encoder_offsets_deg", 9, true);
  const auto l = numbers("left_rotation_deg", 3, true);
  const auto r = numbers("right_rotation_deg", 3, true);
  for (int i = 0; i < 9; ++i) c.encoder_offsets_deg(i) = e[static_cast<std::size_t>(i)];
  for (int i = 0; i < 3; ++i) {
    c.left_rotation_deg(i) = l[static_cast<std::size_t>(i)];
    c.right_rotation_deg(i) = r[static_cast<std::size_t>(i)];
  }
  const auto f = numbers("focal_change_percent", 2, false);
  c.focal_change_percent << f[0], f[1];
  const auto k1 = numbers("k1_change_hundredths", 2, false);
  c.k1_change_hundredths << k1[0], k1[1];
  const auto gain = numbers("encoder_gain_percent", 9, false);
  for (int i = 0; i < 9; ++i) c.encoder_gain_percent(i) = gain[static_cast<std::size_t>(i)];
  return c;
}

}  // namespace icv::localisation
