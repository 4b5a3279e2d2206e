// SPDX-License-Identifier: LGPL-2.1-or-later
#include "render/gl_objects.h"

#include <vector>

#include "render/egl_context.h"

namespace balance {

GlProgram build_compute_program(const std::string &source, const std::string &name) {
  GlShader shader(glCreateShader(GL_COMPUTE_SHADER));
  const char *src = source.c_str();
  glShaderSource(shader.get(), 1, &src, nullptr);
  glCompileShader(shader.get());
  GLint ok = GL_FALSE;
  glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
  auto log_of = [](GLuint obj, bool is_program) {
    GLint len = 0;
    if (is_program)
      glGetProgramiv(obj, GL_INFO_LOG_LENGTH, &len);
    else
      glGetShaderiv(obj, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len > 1 ? len : 1));
    if (is_program)
      glGetProgramInfoLog(obj, len, nullptr, log.data());
    else
      glGetShaderInfoLog(obj, len, nullptr, log.data());
    return std::string(log.data());
  };
  if (!ok) throw GlError("compiling shader '" + name + "' failed: " + log_of(shader.get(), false));
  GlProgram program(glCreateProgram());
  glAttachShader(program.get(), shader.get());
  glLinkProgram(program.get());
  glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
  if (!ok) throw GlError("linking shader '" + name + "' failed: " + log_of(program.get(), true));
  return program;
}

}  // namespace balance
