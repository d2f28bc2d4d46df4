# icv_geometry: the iCub's eye kinematics (head v1 and v2), camera models from icubEyes.ini, and the
# gaze controller's queries (projection, triangulation, ray-plane). Eigen and icv_base only.
icv_library(icv_geometry geometry)
target_link_libraries(icv_geometry PUBLIC Eigen3::Eigen icv_base)
