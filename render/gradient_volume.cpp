// SPDX-License-Identifier: LGPL-2.1-or-later
// See gradient_volume.h.
#include "render/gradient_volume.h"

#include <cstdio>
#include <string>

#include "render/egl_context.h"
#include "render/shader_sources.h"

namespace balance {

bool gradient_volume_fits(glm::ivec3 dims, size_t budget_bytes) {
  if (dims.x < 1 || dims.y < 1 || dims.z < 1) return false;
  const size_t voxels = static_cast<size_t>(dims.x) * dims.y * dims.z;
  return voxels <= budget_bytes / kGradientBytesPerVoxel;
}

void GradientVolume::compute(GLuint volume, glm::ivec3 dims, bool float32) {
  GlProgram &program = program_[float32 ? 1 : 0];
  if (!program) {
    const char *src = shader_source("gradient.comp.glsl");
    if (!src) throw GlError("shader stage missing from the build: gradient.comp.glsl");
    program = build_compute_program(
        std::string("#version 430 core\n#define GRADIENT_FORMAT ") + (float32 ? "rgba32f" : "rgba16f") + "\n" + src,
        "gradient volume");
  }
  const GLenum format = float32 ? GL_RGBA32F : GL_RGBA16F;
  tex_ = make_texture(GL_TEXTURE_3D);
  float32_ = float32;
  glTextureStorage3D(tex_.get(), 1, format, dims.x, dims.y, dims.z);
  glTextureParameteri(tex_.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(tex_.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
    glTextureParameteri(tex_.get(), w, GL_CLAMP_TO_EDGE);
  glUseProgram(program.get());
  glUniform3i(glGetUniformLocation(program.get(), "u_dims"), dims.x, dims.y, dims.z);
  glBindTextureUnit(0, volume);
  glBindImageTexture(0, tex_.get(), 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
  glDispatchCompute(static_cast<GLuint>((dims.x + 7) / 8), static_cast<GLuint>((dims.y + 7) / 8),
                    static_cast<GLuint>(dims.z));
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    tex_.reset();
    char buf[96];
    std::snprintf(buf, sizeof buf, "gradient volume %dx%dx%d: GL error 0x%04x", dims.x, dims.y, dims.z, e);
    throw GlError(buf);
  }
}

}  // namespace balance
