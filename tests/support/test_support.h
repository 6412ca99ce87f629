// Shared test helpers: a GPU context per test binary with validation on; a validation message
// fails the test that caused it.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "gpu/context.h"
#include "radatlas/radatlas.h"

namespace radatlas::test {
/// The test binary's GPU context (lavapipe unless RADATLAS_DEVICE says otherwise), validation on.
gpu::Context& gpu();
/// Fails the current test if the validation layer printed anything since the last call.
void expectNoValidationMessages();
std::string tempDir();   // a fresh directory for this test
/// The message of the radatlas::Error that f throws, or "" when it throws none.
std::string errorOf(const std::function<void()>& f);
/// A unit quad as PLY (ascii or binary little-endian): 4 vertices, the header declaring `faces`
/// of the two triangles written.
std::string quadPly(bool binary, int faces);
}  // namespace radatlas::test
