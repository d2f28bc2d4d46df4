// The Bottles iKinGazeCtrl reads on its streaming input ports [icub-main iKinGazeCtrl
// localizer.cpp handleMonocularInput, xdPort]:
//   /iKinGazeCtrl/xd:i    (x y z)            the fixation point, root frame, metres (a Vector of
//                                            three float64: on the wire a float64 list, tag 266)
//   /iKinGazeCtrl/mono:i  (left|right u v z) a pixel of that camera and the point's depth z along
//                                            the camera's axis, metres; z must be a float64
#pragma once

#include <string>

#include "icv/hw/yarp/bottle.hpp"

namespace icv::hw::yarp {

inline Bottle gaze_xd_bottle(double x, double y, double z) { return Bottle{x, y, z}; }

inline Bottle gaze_mono_bottle(const std::string& eye, double u, double v, double z) {
  return Bottle{Value::string(eye), u, v, z};
}

}  // namespace icv::hw::yarp
