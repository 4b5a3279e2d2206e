// SPDX-License-Identifier: LGPL-2.1-or-later
// RAII owners of OpenGL names.  They must be destroyed with their context
// current (the Raycaster owns them and is destroyed under ScopedCurrent).
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <string>
#include <utility>

namespace balance {

template <typename Traits>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint name) : name_(name) {}
  ~GlName() { reset(); }
  GlName(const GlName &) = delete;
  GlName &operator=(const GlName &) = delete;
  GlName(GlName &&o) noexcept : name_(std::exchange(o.name_, 0)) {}
  GlName &operator=(GlName &&o) noexcept {
    if (this != &o) {
      reset();
      name_ = std::exchange(o.name_, 0);
    }
    return *this;
  }
  void reset() {
    if (name_) Traits::destroy(name_);
    name_ = 0;
  }
  GLuint get() const { return name_; }
  explicit operator bool() const { return name_ != 0; }

 private:
  GLuint name_ = 0;
};

struct TextureTraits {
  static void destroy(GLuint n) { glDeleteTextures(1, &n); }
};
struct BufferTraits {
  static void destroy(GLuint n) { glDeleteBuffers(1, &n); }
};
struct ProgramTraits {
  static void destroy(GLuint n) { glDeleteProgram(n); }
};
struct ShaderTraits {
  static void destroy(GLuint n) { glDeleteShader(n); }
};

using GlTexture = GlName<TextureTraits>;
using GlBuffer = GlName<BufferTraits>;
using GlProgram = GlName<ProgramTraits>;
using GlShader = GlName<ShaderTraits>;

inline GlTexture make_texture(GLenum target) {
  GLuint n = 0;
  glCreateTextures(target, 1, &n);
  return GlTexture(n);
}

inline GlBuffer make_buffer() {
  GLuint n = 0;
  glCreateBuffers(1, &n);
  return GlBuffer(n);
}

// Compiles and links one compute program; throws GlError with the info log.
GlProgram build_compute_program(const std::string &source, const std::string &name);

}  // namespace balance
