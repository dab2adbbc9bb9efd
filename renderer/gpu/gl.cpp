#include "renderer/gpu/gl.h"

namespace trc::gpu {

namespace {

std::string gl_error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "GL error " + std::to_string(e);
  }
}

// A shader's or a program's info log (the driver's words for what failed).
template <class GetIv, class GetLog>
std::string info_log(GLuint id, GetIv get_iv, GetLog get_log) {
  GLint length = 0;
  get_iv(id, GL_INFO_LOG_LENGTH, &length);
  std::string log(size_t(std::max(length, 1)), '\0');
  get_log(id, length, nullptr, log.data());
  return log.c_str();
}

GLuint compile(const std::string& name, GLenum stage, const std::string& source) {
  GLuint s = glCreateShader(stage);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::string log = info_log(s, glGetShaderiv, glGetShaderInfoLog);
    glDeleteShader(s);
    throw GlError(name + ": the " + (stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                  " shader does not compile: " + log);
  }
  return s;
}

}  // namespace

void check(const char* what) {
  GLenum e = glGetError();
  if (e == GL_NO_ERROR) return;
  while (glGetError() != GL_NO_ERROR) {
  }
  throw GlError(std::string(what) + ": " + gl_error_name(e));
}

GLuint compile_program(const std::string& name, const std::string& vertex,
                       const std::string& fragment) {
  GLuint vs = compile(name, GL_VERTEX_SHADER, vertex);
  GLuint fs;
  try {
    fs = compile(name, GL_FRAGMENT_SHADER, fragment);
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::string log = info_log(p, glGetProgramiv, glGetProgramInfoLog);
    glDeleteProgram(p);
    throw GlError(name + ": the program does not link: " + log);
  }
  return p;
}

void Buffer::upload(const void* data, size_t bytes) {
  static const uint32_t zero = 0;
  if (bytes == 0) data = &zero, bytes = sizeof(zero);
  glNamedBufferData(id_, GLsizeiptr(bytes), data, GL_DYNAMIC_DRAW);
  check("glNamedBufferData");
}

void Buffer::download(void* data, size_t bytes) const {
  glGetNamedBufferSubData(id_, 0, GLsizeiptr(bytes), data);
  check("glGetNamedBufferSubData");
}

Texture::Texture(GLenum format, int w, int h) {
  glCreateTextures(GL_TEXTURE_2D, 1, &id_);
  glTextureStorage2D(id_, 1, format, w, h);
  glTextureParameteri(id_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(id_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  check("glTextureStorage2D");
}

void Framebuffer::attach(const std::vector<const Texture*>& color, int w, int h) {
  std::vector<GLenum> draw;
  for (size_t i = 0; i < color.size(); ++i) {
    glNamedFramebufferTexture(id_, GLenum(GL_COLOR_ATTACHMENT0 + i), color[i]->id(), 0);
    draw.push_back(GLenum(GL_COLOR_ATTACHMENT0 + i));
  }
  if (color.empty()) {
    glNamedFramebufferParameteri(id_, GL_FRAMEBUFFER_DEFAULT_WIDTH, w);
    glNamedFramebufferParameteri(id_, GL_FRAMEBUFFER_DEFAULT_HEIGHT, h);
    glNamedFramebufferDrawBuffer(id_, GL_NONE);
  } else {
    glNamedFramebufferDrawBuffers(id_, GLsizei(draw.size()), draw.data());
  }
  GLenum status = glCheckNamedFramebufferStatus(id_, GL_DRAW_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw GlError("framebuffer incomplete (status " + std::to_string(status) + ")");
  check("framebuffer");
}

Limits limits() {
  Limits l;
  GLint viewport[2] = {0, 0}, texture = 0, fb_w = 0, fb_h = 0;
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &texture);
  glGetIntegerv(GL_MAX_FRAMEBUFFER_WIDTH, &fb_w);
  glGetIntegerv(GL_MAX_FRAMEBUFFER_HEIGHT, &fb_h);
  l.max_width = std::min({viewport[0], texture, fb_w});
  l.max_height = std::min({viewport[1], texture, fb_h});
  GLint64 block = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &block);
  l.max_storage_block = size_t(block);
  return l;
}

}  // namespace trc::gpu
