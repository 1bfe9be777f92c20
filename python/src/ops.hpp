// Internal to vkrot._core: the array operations of vkrot.Engine, each prepared as a Call
// (arguments checked with the GIL held; call.hpp runs it, synchronously or behind a Future).
#pragma once

#include <string>

#include "call.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::python {

// point_ops.cpp
Call prepareRotate(Engine& e, py::handle points, py::handle quat, const std::string& order,
                   py::handle out, bool copy);
Call prepareRotateAxisAngle(Engine& e, py::handle points, py::handle axis, py::handle angle,
                            py::handle out, bool copy);
Call prepareRotateRotvec(Engine& e, py::handle points, py::handle rotvec, py::handle out,
                         bool copy);
Call prepareTransform(Engine& e, py::handle points, py::handle pose, py::handle center,
                      const std::string& order, py::handle out, bool copy);
Call prepareDeskew(Engine& e, py::handle points, py::handle times, py::handle startPose,
                   py::handle endPose, py::handle timeRange, bool rotateOnly,
                   const std::string& order, py::handle out, bool copy);

// quat_ops.cpp
Call prepareSlerp(Engine& e, py::handle q0, py::handle q1, py::handle t, const std::string& order,
                  py::handle out, const std::string& path);
Call prepareCompose(Engine& e, py::handle a, py::handle b, const std::string& order,
                    py::handle out);

}  // namespace vkrot::python
