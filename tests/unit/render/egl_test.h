// SPDX-License-Identifier: LGPL-2.1-or-later
// What the GL render tests share: a suite's EGL context, made once for the
// suite and current in each of its tests (without one, every test of the suite
// is skipped with the reason), and the two transfer functions the fast-path
// and brick tests render with.
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <memory>
#include <string>

#include "render/egl_context.h"
#include "render/io/transfer_function.h"

namespace balance::testing {

class EglTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      egl_ = std::make_unique<EglContext>(-1);
    } catch (const std::exception &e) {
      skip_reason_ = e.what();
    }
  }
  static void TearDownTestSuite() { egl_.reset(); }
  // A fixture that adds to SetUp calls this first and returns if IsSkipped().
  void SetUp() override {
    if (!egl_) GTEST_SKIP() << "no EGL context: " << skip_reason_;
    current_ = std::make_unique<EglContext::ScopedCurrent>(*egl_);
  }
  void TearDown() override { current_.reset(); }

  inline static std::unique_ptr<EglContext> egl_;
  inline static std::string skip_reason_;
  std::unique_ptr<EglContext::ScopedCurrent> current_;
};

// Opacity 0 up to a quarter of the window, then a ramp to 0.6: most of a
// volume's cells are empty (skipping has work to do).
inline TransferFunction sparse_tf() {
  return tf_from_points(
      {{0.0f, {0.0f, 0.0f, 0.0f, 0.0f}}, {0.25f, {0.8f, 0.5f, 0.3f, 0.0f}}, {1.0f, {1.0f, 1.0f, 0.9f, 0.6f}}},
      "sparse");
}

// Every value somewhat opaque: no cell is empty.
inline TransferFunction dense_tf() {
  return tf_from_points({{0.0f, {0.1f, 0.2f, 0.6f, 0.01f}}, {1.0f, {1.0f, 0.8f, 0.6f, 0.3f}}}, "dense");
}

}  // namespace balance::testing
