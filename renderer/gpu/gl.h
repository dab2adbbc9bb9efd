// The OpenGL wrapper's GL side: the headers, RAII names for buffers,
// textures, framebuffers and programs, shader compilation with the driver's
// log in the error. Included only by renderer/gpu and cache/gl_splat.cpp.
// GL 4.5 entry points come from libglvnd's libOpenGL (no loader needed).
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <algorithm>
#include <string>
#include <vector>

#include "renderer/gpu/gl_context.h"

namespace trc::gpu {

// Throws GlError naming `what` if GL recorded an error since the last check.
void check(const char* what);

// Compiles and links a vertex + fragment program; GlError with the driver's
// log (and `name`) where either stage or the link fails.
GLuint compile_program(const std::string& name, const std::string& vertex,
                       const std::string& fragment);

// Owning GL names (deleted with the object; the context must be current).
class Buffer {
 public:
  Buffer() { glCreateBuffers(1, &id_); }
  ~Buffer() { glDeleteBuffers(1, &id_); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  // Replaces the contents (at least 4 bytes, so an empty array still binds).
  void upload(const void* data, size_t bytes);
  template <class T>
  void upload(const std::vector<T>& v) {
    upload(v.data(), v.size() * sizeof(T));
  }
  void download(void* data, size_t bytes) const;
  void bind_storage(GLuint binding) const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, id_);
  }
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
};

class Texture {
 public:
  Texture(GLenum format, int w, int h);
  ~Texture() { glDeleteTextures(1, &id_); }
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
};

class Framebuffer {
 public:
  Framebuffer() { glCreateFramebuffers(1, &id_); }
  ~Framebuffer() { glDeleteFramebuffers(1, &id_); }
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;
  // Attaches textures as color attachments 0..n-1 (none: no color writes); checks completeness.
  void attach(const std::vector<const Texture*>& color, int w, int h);
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
};

class Program {
 public:
  Program(const std::string& name, const std::string& vertex, const std::string& fragment)
      : id_(compile_program(name, vertex, fragment)) {}
  ~Program() { glDeleteProgram(id_); }
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  GLuint id() const { return id_; }
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

// Limits the splat sizes its passes by.
struct Limits {
  int max_width = 0, max_height = 0;  // of a framebuffer: viewport, texture and framebuffer limits
  size_t max_storage_block = 0;
};
Limits limits();

}  // namespace trc::gpu
