# icv_localisation: localisers from blob centres and encoders to 3D (geometric + fitted transform, a
# small MLP in Eigen, and the hybrid of both), CSV tables, grouped cross-validation.
icv_library(icv_localisation localisation)
target_link_libraries(icv_localisation PUBLIC icv_geometry Eigen3::Eigen nlohmann_json::nlohmann_json icv_base)
