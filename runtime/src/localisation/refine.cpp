#include "icv/localisation/refine.hpp"

#include "cgpip/dataset.hpp"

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
  try {
    GeometryCorrection c;
    const auto e = j.at("encoder_offsets_deg").get<std::vector<double>>();
    const auto l = j.at("left_rotation_deg").get<std::vector<double>>();
    const auto r = j.at("right_rotation_deg").get<std::vector<double>>();
    if (e.size() != 9 || l.size() != 3 || r.size() != 3) throw cgpip::InputError("wrong lengths (9, 3, 3)");
    for (int i = 0; i < 9; ++i) c.encoder_offsets_deg(i) = e[static_cast<std::size_t>(i)];
    for (int i = 0; i < 3; ++i) {
      c.left_rotation_deg(i) = l[static_cast<std::size_t>(i)];
      c.right_rotation_deg(i) = r[static_cast<std::size_t>(i)];
    }
    const auto f = j.value("focal_change_percent", std::vector<double>{0.0, 0.0});
    if (f.size() != 2) throw cgpip::InputError("focal_change_percent needs 2 values");
    c.focal_change_percent << f[0], f[1];
    const auto k1 = j.value("k1_change_hundredths", std::vector<double>{0.0, 0.0});
    if (k1.size() != 2) throw cgpip::InputError("k1_change_hundredths needs 2 values");
    c.k1_change_hundredths << k1[0], k1[1];
    const auto gain = j.value("encoder_gain_percent", std::vector<double>(9, 0.0));
    if (gain.size() != 9) throw cgpip::InputError("encoder_gain_percent needs 9 values");
    for (int i = 0; i < 9; ++i) c.encoder_gain_percent(i) = gain[static_cast<std::size_t>(i)];
    return c;
  } catch (const nlohmann::json::exception& ex) {
    throw cgpip::InputError(what + ": correction: " + ex.what());
  } catch (const cgpip::InputError& ex) {
    throw cgpip::InputError(what + ": correction: " + ex.what());
  }
}

}  // namespace icv::localisation
