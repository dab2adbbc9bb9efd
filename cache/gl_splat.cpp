#include "cache/gl_splat.h"

#include <cstdint>
#include <cstring>

#include "cache/hsh.h"
#include "renderer/core/error.h"
#include "renderer/gpu/gl.h"

namespace trc {

namespace {

// Instanced quads: per instance (record slot in its batch, record id) and
// its rectangle (x0, y0, x1, y1) in screen pixels, clipped here to the rows
// drawn. Vertex attributes, not a storage buffer: GL 4.5 guarantees none in
// the vertex stage.
const char* kVertex = R"(#version 450 core
layout(location = 0) in ivec2 a_item;
layout(location = 1) in ivec4 a_rect;
uniform int u_y0;     // first screen row of the G-buffer rows drawn
uniform int u_h;      // their count (the framebuffer's height)
uniform int u_S;      // samples side by side per pixel (framebuffer width = W * S)
uniform float u_fbw;  // framebuffer width
flat out int v_slot;
flat out int v_id;
void main() {
  v_slot = a_item.x;
  v_id = a_item.y;
  int x0 = a_rect.x * u_S, x1 = a_rect.z * u_S;
  int y0 = max(a_rect.y, u_y0) - u_y0, y1 = min(a_rect.w, u_y0 + u_h) - u_y0;
  if (y1 <= y0) {  // not in these rows: a quad of no area
    gl_Position = vec4(-2.0, -2.0, 0.0, 1.0);
    return;
  }
  float x = float((gl_VertexID & 1) != 0 ? x1 : x0), y = float((gl_VertexID & 2) != 0 ? y1 : y0);
  gl_Position = vec4(2.0 * x / u_fbw - 1.0, 2.0 * y / float(u_h) - 1.0, 0.0, 1.0);
}
)";

// Record layouts (floats): both start p[3] n[3] R.
//   irradiance: E[3] at 7, grad_r[c] at 10 + 3c, grad_p[c] at 19 + 3c: 28 floats
//   radiance:   t[3] at 7, lambda_k[c] at 10 + 3k + c, grad_kc at 10 + 3K + 3 (3k + c)
// Compiled once per record kind (KIND 0 irradiance, 1 radiance), so that a
// program holds one contribution only.
const char* kFragment = R"(
layout(std430, binding = 0) readonly buffer Points { float gpn[]; };  // p, n: 6 per point
layout(std430, binding = 1) readonly buffer Mask { uint gmask[]; };
layout(std430, binding = 2) readonly buffer Brdf { float gF[]; };     // K per point
layout(std430, binding = 3) readonly buffer Records { float rec[]; };
layout(std430, binding = 6) buffer Coverage { uint coverage[]; };
layout(std430, binding = 7) buffer Strongest { uint strongest[]; };
uniform int u_W, u_spp, u_S, u_s0;
uniform int u_shade;  // contribution as well as weight
uniform int u_count;  // count coverage
uniform int u_pass;   // 0: sums and the largest weight; 1: the id of the largest weight
uniform int u_order, u_stride;
uniform float u_a;
layout(binding = 0) uniform sampler2D u_max;
flat in int v_slot;
flat in int v_id;
layout(location = 0) out vec4 o_sum;
layout(location = 1) out float o_max;

vec3 at(int i) { return vec3(rec[i], rec[i + 1], rec[i + 2]); }

// Imath's dot, in its order and unfused: Ward's sqrt(1 - n . n_K) turns one
// ulp of a dot product near 1 into a visible change of weight.
float dot3(vec3 a, vec3 b) {
  precise float r = a.x * b.x + a.y * b.y + a.z * b.z;
  return r;
}

// weighting.h: extrapolate()
vec3 irradiance(int r, vec3 p, vec3 n, vec3 rp, vec3 rn) {
  vec3 axis = cross(rn, n), d = p - rp, c;
  for (int k = 0; k < 3; ++k)
    c[k] = max(0.0, rec[r + 7 + k] + dot(axis, at(r + 10 + 3 * k)) + dot(d, at(r + 19 + 3 * k)));
  return c;
}

// radiance_interpolation.h: glossy_contribution(), coefficient by coefficient.
vec3 lambda(int r, int K, int k, vec3 d) {
  int g = r + 10 + 3 * K + 9 * k;
  return vec3(rec[r + 10 + 3 * k] + dot(d, at(g)), rec[r + 11 + 3 * k] + dot(d, at(g + 3)),
              rec[r + 12 + 3 * k] + dot(d, at(g + 6)));
}
vec3 glossy(int r, int i, vec3 p, vec3 n, vec3 rp) {
  int K = u_order * u_order;
  vec3 d = p - rp;
  // math.h Frame(n) (copysign: -0 counts as negative)
  float sgn = (floatBitsToUint(n.z) & 0x80000000u) != 0u ? -1.0 : 1.0;
  float a = -1.0 / (sgn + n.z), c = n.x * n.y * a;
  vec3 ft = vec3(1.0 + sgn * n.x * n.x * a, sgn * c, -sgn * n.x);
  vec3 fb = vec3(c, sgn + n.y * n.y * a, -n.y);
  vec3 rt = at(r + 7), t = rt - n * dot(rt, n);
  float ty = dot(t, fb), tx = dot(t, ft);
  float gamma = tx == 0.0 && ty == 0.0 ? 0.0 : atan(ty, tx);
  vec3 sum = vec3(0.0);
  int f = i * K;
  for (int l = 0; l < u_order; ++l) {
    int k0 = l * l + l;
    for (int m = -l; m <= l; ++m) {
      int am = abs(m);
      vec3 A = lambda(r, K, k0 + am, d), v;
      if (m == 0) {
        v = A;
      } else {
        vec3 B = lambda(r, K, k0 - am, d);
        float cs = cos(float(am) * gamma), sn = sin(float(am) * gamma);
        v = m > 0 ? A * cs - B * sn : A * sn + B * cs;
      }
      sum += v * gF[f + k0 + m];
    }
  }
  return sum;
}

void main() {
  ivec2 frag = ivec2(gl_FragCoord.xy);
  int i = (frag.y * u_W + frag.x / u_S) * u_spp + u_s0 + frag.x % u_S;
  if (gmask[i] == 0u) discard;
  vec3 p = vec3(gpn[6 * i], gpn[6 * i + 1], gpn[6 * i + 2]);
  vec3 n = vec3(gpn[6 * i + 3], gpn[6 * i + 4], gpn[6 * i + 5]);
  int r = v_slot * u_stride;
  vec3 rp = at(r), rn = at(r + 3);
  float R = rec[r + 6];
  // weighting.h: record_weight(), unfused as the CPU computes it. With IEEE
  // division and square root (llvmpipe) the weights are the CPU's bits; a
  // driver that approximates them (within ~2 ulp) may flip a point whose
  // error is within that of a, and so a record's coverage by one.
  precise vec3 d = p - rp;
  precise float cosn = min(1.0, dot3(n, rn));
  precise float e = sqrt(dot3(d, d)) / R + sqrt(max(0.0, 1.0 - cosn));
  if (!(e < u_a)) discard;
  precise float front = dot3(d, 0.5 * (n + rn));
  if (!(front > -0.01 * R)) discard;
  precise float w = 1.0 / max(e, 1e-6);
  if (u_pass == 1) {
    if (w == texelFetch(u_max, frag, 0).r) atomicMin(strongest[i], uint(v_id));
    discard;
  }
  if (u_count != 0) atomicAdd(coverage[v_id], 1u);
  vec3 c = vec3(0.0);
#if KIND == 0
  if (u_shade != 0) c = irradiance(r, p, n, rp, rn);
#else
  if (u_shade != 0) c = glossy(r, i, p, n, rp);
#endif
  o_sum = vec4(c * w, w);
  o_max = w;
}
)";

struct Batch {
  gpu::Buffer records, items;
  int count = 0;
};

}  // namespace

struct GlSplat::Impl {
  // One loaded record set per kind (irradiance, radiance), so that shading
  // can splat both kinds over each strip without uploading them again.
  struct Set {
    std::vector<std::unique_ptr<Batch>> batches;
    int order = 0, stride = 0;
    float a = 0;
    uint32_t id_bound = 0;
  };
  std::unique_ptr<gpu::Context> ctx;
  std::unique_ptr<gpu::Program> programs[2];  // per record kind
  gpu::Limits limits, driver;
  Set sets[2];
  std::unique_ptr<gpu::Buffer> points, mask, F, coverage, strongest;
  GLuint vao = 0;

  // Records of one store as floats, batched so that a batch fits one storage block.
  template <class Rec, class Write>
  void load(const BasicRecordStore<Rec>& store, const Camera& cam, int kind, int order, int stride,
            const Write& write) {
    gpu::Context::Scope scope(*ctx);
    Set& set = sets[kind];
    set.order = order, set.stride = stride;
    set.a = store.accuracy();
    set.id_bound = store.id_bound();
    set.batches.clear();
    // Records of a batch fit one storage block, and their floats an int index.
    size_t per_batch = std::min<size_t>(limits.max_storage_block / (size_t(stride) * 4),
                                        size_t(INT32_MAX) / size_t(stride));
    per_batch = std::max<size_t>(1, per_batch);
    std::vector<float> recs;
    std::vector<int32_t> items;
    auto flush = [&] {
      if (items.empty()) return;
      auto b = std::make_unique<Batch>();
      b->records.upload(recs);
      b->items.upload(items);
      b->count = int(items.size() / 6);
      set.batches.push_back(std::move(b));
      recs.clear(), items.clear();
    };
    for (uint32_t id = 0; id < store.id_bound(); ++id) {
      if (!store.alive(id)) continue;
      const Rec& r = store[id];
      int x0, y0, x1, y1;
      if (!splat_bounds(cam, r.p, set.a * r.R, x0, y0, x1, y1)) continue;
      int slot = int(items.size() / 6);
      items.insert(items.end(), {slot, int32_t(id), x0, y0, x1, y1});
      size_t base = recs.size();
      recs.resize(base + size_t(stride), 0.f);
      float* f = &recs[base];
      f[0] = r.p.x, f[1] = r.p.y, f[2] = r.p.z, f[3] = r.n.x, f[4] = r.n.y, f[5] = r.n.z;
      f[6] = r.R;
      write(r, f);
      if (size_t(slot + 1) == per_batch) flush();
    }
    flush();
  }
};

GlSplat::GlSplat() : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  // Made in each candidate context until one links the programs.
  auto setup = [&m] {
    try {
      for (int kind = 0; kind < 2; ++kind)
        m.programs[kind] = std::make_unique<gpu::Program>(
            kind ? "the GPU splat (radiance)" : "the GPU splat (irradiance)", kVertex,
            "#version 450 core\n#define KIND " + std::to_string(kind) + "\n" + kFragment);
    } catch (...) {
      m.programs[0].reset(), m.programs[1].reset();
      throw;
    }
  };
  m.ctx = gpu::Context::create(setup);
  gpu::Context::Scope scope(*m.ctx);
  m.limits = m.driver = gpu::limits();
  m.points = std::make_unique<gpu::Buffer>();
  m.mask = std::make_unique<gpu::Buffer>();
  m.F = std::make_unique<gpu::Buffer>();
  m.coverage = std::make_unique<gpu::Buffer>();
  m.strongest = std::make_unique<gpu::Buffer>();
  // Per instance: (slot, id) at 0, the rectangle at 8 bytes; 24 bytes an item.
  glCreateVertexArrays(1, &m.vao);
  glEnableVertexArrayAttrib(m.vao, 0);
  glVertexArrayAttribIFormat(m.vao, 0, 2, GL_INT, 0);
  glVertexArrayAttribBinding(m.vao, 0, 0);
  glEnableVertexArrayAttrib(m.vao, 1);
  glVertexArrayAttribIFormat(m.vao, 1, 4, GL_INT, 8);
  glVertexArrayAttribBinding(m.vao, 1, 0);
  glVertexArrayBindingDivisor(m.vao, 0, 1);
  gpu::check("GlSplat setup");
}

GlSplat::~GlSplat() {
  // GL objects are freed in their context, which is destroyed last. Where it
  // cannot be made current, destroying the context frees them.
  try {
    gpu::Context::Scope scope(*impl_->ctx);
    glDeleteVertexArrays(1, &impl_->vao);
    impl_->sets[0].batches.clear(), impl_->sets[1].batches.clear();
    impl_->programs[0].reset(), impl_->programs[1].reset();
    impl_->points.reset(), impl_->mask.reset(), impl_->F.reset();
    impl_->coverage.reset(), impl_->strongest.reset();
  } catch (const gpu::GlError&) {
  }
}

const std::string& GlSplat::renderer() const {
  return impl_->ctx->renderer();
}

bool GlSplat::software() const {
  return impl_->ctx->software();
}

void GlSplat::limit(size_t storage_bytes, int width) {
  Impl& m = *impl_;
  m.limits = m.driver;
  if (storage_bytes)
    m.limits.max_storage_block = std::min(storage_bytes, m.driver.max_storage_block);
  if (width) m.limits.max_width = std::min(width, m.driver.max_width);
}

void GlSplat::load(const RecordStore& store, const Camera& cam) {
  impl_->load(store, cam, 0, 0, 28, [](const IrradianceRecord& r, float* f) {
    for (int c = 0; c < 3; ++c) {
      f[7 + c] = r.E[c];
      for (int j = 0; j < 3; ++j) {
        f[10 + 3 * c + j] = r.grad_r[c][j];
        f[19 + 3 * c + j] = r.grad_p[c][j];
      }
    }
  });
}

void GlSplat::load(const RadianceStore& store, const Camera& cam) {
  int order = 0;
  for (uint32_t id = 0; id < store.id_bound() && !order; ++id)
    if (store.alive(id)) order = store[id].order;
  const int K = hsh::count(order);
  impl_->load(store, cam, 1, order, 10 + 12 * K, [K](const RadianceRecord& r, float* f) {
    TRC_CHECK(hsh::count(r.order) == K, "radiance records of one store share an order");
    f[7] = r.t.x, f[8] = r.t.y, f[9] = r.t.z;
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 3; ++c) {
        f[10 + 3 * k + c] = r.lambda[size_t(k)][c];
        const V3f& g = r.grad[size_t(k) * 3 + size_t(c)];
        float* o = &f[10 + 3 * K + 3 * (3 * k + c)];
        o[0] = g.x, o[1] = g.y, o[2] = g.z;
      }
  });
}

SplatResult GlSplat::run(const GBuffer& gb, const std::vector<uint8_t>& mask, const Options& o) {
  Impl& m = *impl_;
  const int kind = o.radiance ? 1 : 0;
  const Impl::Set& set = m.sets[kind];
  ++runs_;
  gpu::Context::Scope scope(*m.ctx);
  const size_t N = gb.size();
  const int W = gb.width, H = gb.height, spp = gb.spp, K = hsh::count(set.order);
  const bool radiance_shade = o.shade && o.radiance;
  const bool strongest = o.strongest && o.shade;
  TRC_CHECK(mask.size() == N, "a mask per G-buffer point");
  TRC_CHECK(!radiance_shade || o.F, "radiance shading needs the BRDF coefficients");
  // Samples side by side: as many as the viewport and a texture allow; rows
  // in chunks whose points (and BRDF coefficients) fit one storage block
  // and whose sums one read-back.
  const int wide = m.limits.max_width, tall = m.limits.max_height;
  const int S = std::min(spp, wide / std::max(1, W));
  const size_t row_points = size_t(W) * size_t(spp);
  size_t row_bytes = std::max(row_points * 24, radiance_shade ? row_points * size_t(K) * 4 : 0);
  // (the shader's indices, 6 i and K i + k, stay ints)
  size_t rows = std::min({m.limits.max_storage_block / std::max<size_t>(1, row_bytes),
                          size_t(INT32_MAX) / (size_t(W) * size_t(std::max(S, 1)) * 16),
                          size_t(INT32_MAX) / (row_points * size_t(std::max(6, K))), size_t(tall)});
  if (S < 1 || rows < 1)
    throw gpu::GlError("the GPU splat: a G-buffer " + std::to_string(W) + " wide with " +
                       std::to_string(spp) + " samples per pixel exceeds the driver's limits (" +
                       std::to_string(wide) + " pixels, " +
                       std::to_string(m.limits.max_storage_block) + "-byte storage blocks)");

  const gpu::Program& program = *m.programs[kind];
  glUseProgram(program.id());
  glBindVertexArray(m.vao);
  glUniform1i(program.uniform("u_W"), W);
  glUniform1i(program.uniform("u_spp"), spp);
  glUniform1i(program.uniform("u_shade"), o.shade ? 1 : 0);
  glUniform1i(program.uniform("u_order"), set.order);
  glUniform1i(program.uniform("u_stride"), set.stride);
  glUniform1f(program.uniform("u_a"), set.a);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  if (o.coverage && size_t(set.id_bound) * 4 > m.limits.max_storage_block)
    throw gpu::GlError("the GPU splat: coverage for " + std::to_string(set.id_bound) +
                       " records exceeds the driver's storage block (" +
                       std::to_string(m.limits.max_storage_block) + " bytes)");
  // Coverage sums over every chunk.
  m.coverage->upload(
      std::vector<uint32_t>(o.coverage ? std::max<uint32_t>(1, set.id_bound) : 1, 0u));
  m.coverage->bind_storage(6);

  SplatResult out;
  out.weight.assign(N, 0.f);
  if (o.shade) out.value.assign(N, Color(0));
  if (strongest) out.strongest.assign(N, 0);
  auto draw = [&] {
    for (const auto& b : set.batches) {
      b->records.bind_storage(3);
      glVertexArrayVertexBuffer(m.vao, 0, b->items.id(), 0, 6 * sizeof(int32_t));
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, b->count);
    }
  };
  std::vector<float> pn, sums;
  std::vector<uint32_t> mk, heavy;
  for (int r0 = 0; r0 < H; r0 += int(rows)) {
    const int h = std::min(int(rows), H - r0);
    const size_t first = size_t(r0) * row_points, count = size_t(h) * row_points;
    // The chunk's points, mask and (radiance) BRDF coefficients.
    pn.resize(count * 6);
    mk.resize(count);
    for (size_t k = 0; k < count; ++k) {
      const V3f &p = gb.p[first + k], &n = gb.n[first + k];
      float* f = &pn[k * 6];
      f[0] = p.x, f[1] = p.y, f[2] = p.z, f[3] = n.x, f[4] = n.y, f[5] = n.z;
      mk[k] = mask[first + k];
    }
    m.points->upload(pn);
    m.mask->upload(mk);
    if (radiance_shade)
      m.F->upload(o.F + first * size_t(K), count * size_t(K) * 4);
    else
      m.F->upload(nullptr, 0);
    m.strongest->upload(std::vector<uint32_t>(strongest ? count : 1, 0xffffffffu));
    m.points->bind_storage(0);
    m.mask->bind_storage(1);
    m.F->bind_storage(2);
    m.strongest->bind_storage(7);
    glUniform1i(program.uniform("u_y0"), gb.y0 + r0);
    glUniform1i(program.uniform("u_h"), h);
    for (int s0 = 0; s0 < spp; s0 += S) {
      const int group = std::min(S, spp - s0), fbw = W * group;
      gpu::Texture sum(GL_RGBA32F, fbw, h), heaviest(GL_R32F, fbw, h);
      gpu::Framebuffer fb;
      fb.attach({&sum, &heaviest}, fbw, h);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fb.id());
      glViewport(0, 0, fbw, h);
      const float clear[4] = {0, 0, 0, 0};
      glClearNamedFramebufferfv(fb.id(), GL_COLOR, 0, clear);
      glClearNamedFramebufferfv(fb.id(), GL_COLOR, 1, clear);
      glEnablei(GL_BLEND, 0);
      glBlendEquationi(0, GL_FUNC_ADD);
      glBlendFunci(0, GL_ONE, GL_ONE);
      glEnablei(GL_BLEND, 1);
      glBlendEquationi(1, GL_MAX);
      glBlendFunci(1, GL_ONE, GL_ONE);
      glUniform1i(program.uniform("u_S"), group);
      glUniform1i(program.uniform("u_s0"), s0);
      glUniform1f(program.uniform("u_fbw"), float(fbw));
      glUniform1i(program.uniform("u_pass"), 0);
      glUniform1i(program.uniform("u_count"), o.coverage ? 1 : 0);
      draw();
      if (strongest) {  // the id whose weight equals the largest: the lowest, as the CPU's
        gpu::Framebuffer none;
        none.attach({}, fbw, h);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, none.id());
        glBindTextureUnit(0, heaviest.id());
        glUniform1i(program.uniform("u_pass"), 1);
        glUniform1i(program.uniform("u_count"), 0);
        draw();
        glBindTextureUnit(0, 0);
      }
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
      sums.resize(size_t(fbw) * size_t(h) * 4);
      glGetTextureImage(sum.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(sums.size() * 4), sums.data());
      gpu::check("the GPU splat");
      for (int y = 0; y < h; ++y)
        for (int fx = 0; fx < fbw; ++fx) {
          const float* v = &sums[(size_t(y) * size_t(fbw) + size_t(fx)) * 4];
          size_t i = gb.index(fx / group, gb.y0 + r0 + y, s0 + fx % group);
          out.weight[i] = v[3];
          if (o.shade && v[3] > 0) out.value[i] = Color(v[0], v[1], v[2]) / v[3];
        }
    }
    if (strongest) {
      glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
      heavy.resize(count);
      m.strongest->download(heavy.data(), count * 4);
      for (size_t k = 0; k < count; ++k)
        out.strongest[first + k] = heavy[k] == 0xffffffffu ? 0 : heavy[k];
    }
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  if (o.coverage) {
    o.coverage->assign(set.id_bound, 0);
    if (set.id_bound) m.coverage->download(o.coverage->data(), size_t(set.id_bound) * 4);
  }
  glUseProgram(0);
  gpu::check("the GPU splat read-back");
  return out;
}

}  // namespace trc
