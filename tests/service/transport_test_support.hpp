// Helpers shared by the transport tests (transport_test.cpp, transport_regions_test.cpp,
// transport_metrics_test.cpp).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "service/regions.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service::test {

// The message of the vkrot::Error `f` throws ("" if it throws none).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const vkrot::Error& e) {
    return e.what();
  }
  return "";
}

// The reason of the RegionError `f` throws (a test failure if it throws none).
template <class F>
RegionError::Reason reasonOf(F&& f) {
  try {
    f();
  } catch (const RegionError& e) {
    return e.reason();
  }
  ADD_FAILURE() << "no RegionError thrown";
  return RegionError::Reason::Invalid;
}

}  // namespace vkrot::service::test
