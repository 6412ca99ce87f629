#include "support/test_support.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <unistd.h>

namespace radatlas::test {

namespace {
std::shared_ptr<gpu::Context>* g_ctx = nullptr;
}

gpu::Context& gpu() {
  static std::shared_ptr<gpu::Context> ctx = [] {
    gpu::ContextOptions o;
    o.validation = true;
    if (const char* d = std::getenv("RADATLAS_DEVICE")) o.device = d;
    return gpu::createContext(o);
  }();
  g_ctx = &ctx;
  return *ctx;
}

void expectNoValidationMessages() {
  for (const std::string& m : gpu().takeValidationMessages()) ADD_FAILURE() << "Vulkan validation: " << m;
}

std::string tempDir() {
  static std::atomic<int> n{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path p = std::filesystem::temp_directory_path() /
      ("radatlas-test-" + std::to_string(::getpid()) + "-" + (info ? std::string(info->name()) : "x") + "-" +
       std::to_string(n++));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

namespace {
// ctest runs each test in its own process: a validation message seen during the run fails it
// here, even when the test itself forgot to call expectNoValidationMessages().
class ValidationEnvironment : public ::testing::Environment {
  void TearDown() override {
    if (g_ctx && *g_ctx) expectNoValidationMessages();
  }
};
const bool g_registered = [] {
  ::testing::AddGlobalTestEnvironment(new ValidationEnvironment);
  return true;
}();
}  // namespace
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string quadPly(bool binary, int faces) {
  std::string h = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                  " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
  if (!binary) return h + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  const float v[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  h.append(reinterpret_cast<const char*>(v), sizeof v);
  const int32_t f[2][3] = {{0, 1, 2}, {0, 2, 3}};
  for (auto& t : f) {
    h.push_back(3);
    h.append(reinterpret_cast<const char*>(t), sizeof t);
  }
  return h;
}

}  // namespace radatlas::test
