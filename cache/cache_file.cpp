#include "cache/cache_file.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/film/image_io.h"

namespace trc {

IrradianceRecord RecordVersion::at(int f) const {
  IrradianceRecord r = record;
  float age = float(f - born);
  r.E = record.E + gE * age;
  for (int c = 0; c < 3; ++c) {
    r.grad_r[c] = record.grad_r[c] + g_r[c] * age;
    r.grad_p[c] = record.grad_p[c] + g_p[c] * age;
  }
  return r;
}

RadianceRecord RadianceVersion::at(int f) const {
  RadianceRecord r = record;
  float age = float(f - born);
  for (size_t k = 0; k < g_lambda.size() && k < r.lambda.size(); ++k) r.lambda[k] += g_lambda[k] * age;
  return r;
}

namespace {

uint64_t fnv1a(const char* data, size_t n, uint64_t h = 0xcbf29ce484222325ull) {
  for (size_t i = 0; i < n; ++i) {
    h ^= uint8_t(data[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void put_v3(const V3f& v) { put(v.x), put(v.y), put(v.z); }
  void bytes(const std::string& s) { buf_ += s; }
  std::string& data() { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(const std::string& data, const std::string& file) : d_(data), file_(file) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > d_.size()) throw InputError(file_, "", "truncated cache file");
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  V3f get_v3() {
    float x = get<float>(), y = get<float>(), z = get<float>();
    return V3f(x, y, z);
  }
  std::string bytes(size_t n) {
    if (pos_ + n > d_.size()) throw InputError(file_, "", "truncated cache file");
    std::string s = d_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  const std::string& d_;
  std::string file_;
  size_t pos_ = 0;
};

void put_version(Writer& w, const RecordVersion& v) {
  w.put(v.slot), w.put(v.born), w.put(v.end), w.put(uint8_t((v.replaces ? 1 : 0) | (v.continues ? 2 : 0)));
  const IrradianceRecord& r = v.record;
  w.put_v3(r.p), w.put_v3(r.n), w.put_v3(V3f(r.E.x, r.E.y, r.E.z)), w.put(r.R);
  for (int c = 0; c < 3; ++c) w.put_v3(r.grad_r[c]);
  for (int c = 0; c < 3; ++c) w.put_v3(r.grad_p[c]);
  w.put_v3(V3f(v.gE.x, v.gE.y, v.gE.z));
  for (int c = 0; c < 3; ++c) w.put_v3(v.g_r[c]);
  for (int c = 0; c < 3; ++c) w.put_v3(v.g_p[c]);
}

RecordVersion get_version(Reader& rd) {
  RecordVersion v;
  v.slot = rd.get<uint32_t>();
  v.born = rd.get<int32_t>();
  v.end = rd.get<int32_t>();
  uint8_t flags = rd.get<uint8_t>();
  v.replaces = (flags & 1) != 0;
  v.continues = (flags & 2) != 0;
  IrradianceRecord& r = v.record;
  r.p = rd.get_v3();
  r.n = rd.get_v3();
  V3f e = rd.get_v3();
  r.E = Color(e.x, e.y, e.z);
  r.R = rd.get<float>();
  for (int c = 0; c < 3; ++c) r.grad_r[c] = rd.get_v3();
  for (int c = 0; c < 3; ++c) r.grad_p[c] = rd.get_v3();
  r.frame = v.born;
  V3f g = rd.get_v3();
  v.gE = Color(g.x, g.y, g.z);
  for (int c = 0; c < 3; ++c) v.g_r[c] = rd.get_v3();
  for (int c = 0; c < 3; ++c) v.g_p[c] = rd.get_v3();
  return v;
}

void put_radiance(Writer& w, const RadianceVersion& v) {
  w.put(v.slot), w.put(v.born), w.put(v.end), w.put(uint8_t(v.replaces));
  const RadianceRecord& r = v.record;
  w.put_v3(r.p), w.put_v3(r.n), w.put_v3(r.t), w.put(r.R), w.put(uint32_t(r.order));
  for (const Color& c : r.lambda) w.put_v3(V3f(c.x, c.y, c.z));
  for (const V3f& g : r.grad) w.put_v3(g);
  w.put(uint8_t(!v.g_lambda.empty()));
  for (const Color& c : v.g_lambda) w.put_v3(V3f(c.x, c.y, c.z));
}

RadianceVersion get_radiance(Reader& rd, const std::string& file) {
  RadianceVersion v;
  v.slot = rd.get<uint32_t>();
  v.born = rd.get<int32_t>();
  v.end = rd.get<int32_t>();
  v.replaces = rd.get<uint8_t>() != 0;
  RadianceRecord& r = v.record;
  r.p = rd.get_v3();
  r.n = rd.get_v3();
  r.t = rd.get_v3();
  r.R = rd.get<float>();
  uint32_t order = rd.get<uint32_t>();
  if (order > 16) throw InputError(file, "", "cache file: radiance record with " + std::to_string(order) + " bands");
  r.order = int(order);
  r.frame = v.born;
  size_t K = size_t(order) * order;
  r.lambda.resize(K);
  for (Color& c : r.lambda) c = rd.get_v3();
  r.grad.resize(K * 3);
  for (V3f& g : r.grad) g = rd.get_v3();
  if (rd.get<uint8_t>()) {
    v.g_lambda.resize(K);
    for (Color& c : v.g_lambda) c = rd.get_v3();
  }
  return v;
}

}  // namespace

uint64_t bytes_hash(const std::string& bytes) { return fnv1a(bytes.data(), bytes.size()); }

uint64_t file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return 0;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  return fnv1a(s.data(), s.size());
}

void write_cache_file(const std::string& path, const nlohmann::json& header,
                      const std::vector<RecordVersion>& versions,
                      const std::vector<RadianceVersion>& radiance) {
  Writer w;
  w.bytes("TRCCACHE");
  w.put(kCacheFileVersion);
  std::string h = header.dump();
  w.put(uint64_t(h.size()));
  w.bytes(h);
  w.put(uint64_t(versions.size()));
  for (const RecordVersion& v : versions) put_version(w, v);
  w.put(uint64_t(radiance.size()));
  for (const RadianceVersion& v : radiance) put_radiance(w, v);
  w.put(fnv1a(w.data().data(), w.data().size()));
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  std::string tmp = temporary_name(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(w.data().data(), std::streamsize(w.data().size()));
    if (!out) throw RenderError("cannot write cache file " + tmp);
  }
  publish_file(tmp, path);
}

CacheFileData read_cache_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open cache file");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string d = ss.str();
  if (d.size() < 8 || d.compare(0, 8, "TRCCACHE") != 0) throw InputError(path, "", "not a trc cache file");
  Reader rd(d, path);
  rd.bytes(8);
  uint32_t version = rd.get<uint32_t>();
  if (version != kCacheFileVersion)
    throw InputError(path, "", "cache file version " + std::to_string(version) + ", this trc reads version " +
                                   std::to_string(kCacheFileVersion));
  if (d.size() < 8 + 4 + 8 + 8 + 8) throw InputError(path, "", "truncated cache file");
  uint64_t stored;
  std::memcpy(&stored, d.data() + d.size() - 8, 8);
  if (stored != fnv1a(d.data(), d.size() - 8))
    throw InputError(path, "", "cache file is truncated or corrupt (checksum mismatch)");
  CacheFileData out;
  uint64_t hl = rd.get<uint64_t>();
  try {
    out.header = nlohmann::json::parse(rd.bytes(size_t(hl)));
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, "", "cache file header is not valid JSON");
  }
  uint64_t n = rd.get<uint64_t>();
  out.versions.reserve(size_t(n));
  for (uint64_t i = 0; i < n; ++i) out.versions.push_back(get_version(rd));
  uint64_t nr = rd.get<uint64_t>();
  for (uint64_t i = 0; i < nr; ++i) out.radiance.push_back(get_radiance(rd, path));
  return out;
}

}  // namespace trc
