#include "cache/cache_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/scene/json_syntax.h"

namespace trc {

IrradianceRecord RecordVersion::at(int f) const {
  IrradianceRecord r = record;
  float age = float(int64_t(f) - int64_t(born));
  r.E = record.E + gE * age;
  for (int c = 0; c < 3; ++c) {
    r.grad_r[c] = record.grad_r[c] + g_r[c] * age;
    r.grad_p[c] = record.grad_p[c] + g_p[c] * age;
  }
  return r;
}

RadianceRecord RadianceVersion::at(int f) const {
  RadianceRecord r = record;
  float age = float(int64_t(f) - int64_t(born));
  for (size_t k = 0; k < g_lambda.size() && k < r.lambda.size(); ++k)
    r.lambda[k] += g_lambda[k] * age;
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
    if (sizeof(T) > remaining()) throw InputError(file_, "", "truncated cache file");
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  V3f get_v3() {
    float x = get<float>(), y = get<float>(), z = get<float>();
    return V3f(x, y, z);
  }
  size_t remaining() const { return d_.size() - pos_; }
  size_t pos() const { return pos_; }
  std::string bytes(size_t n) {
    if (n > remaining()) throw InputError(file_, "", "truncated cache file");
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
  w.put(v.slot), w.put(v.born), w.put(v.end),
      w.put(uint8_t((v.replaces ? 1 : 0) | (v.continues ? 2 : 0)));
  w.put(v.instance);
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
  v.instance = rd.get<int32_t>();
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

RadianceVersion get_radiance(Reader& rd, const std::string& file, uint32_t bands) {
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
  if (order != bands)
    throw InputError(file, "",
                     "radiance record with " + std::to_string(order) + " bands, the header says " +
                         std::to_string(bands));
  r.order = int(order);
  r.frame = v.born;
  size_t K = size_t(order) * order;
  if (K * 4 * 12 + 1 > rd.remaining()) throw InputError(file, "", "truncated cache file");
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

uint64_t bytes_hash(const std::string& bytes) {
  return fnv1a(bytes.data(), bytes.size());
}

uint64_t file_hash(const std::string& path) {
  try {
    std::string s = read_input_file(path, kMaxBinaryFileBytes, "scene file");
    return fnv1a(s.data(), s.size());
  } catch (const InputError&) {
    return 0;
  }
}

void write_cache_file(const std::string& path, const nlohmann::json& header,
                      const std::vector<RecordVersion>& versions,
                      const std::vector<RadianceVersion>& radiance) {
  Writer w;
  w.bytes(kCacheMagic);
  w.put(kCacheFileVersion);
  std::string h = header.dump();
  w.put(uint64_t(h.size()));
  w.bytes(h);
  w.put(uint64_t(versions.size()));
  for (const RecordVersion& v : versions) put_version(w, v);
  w.put(uint64_t(radiance.size()));
  for (const RadianceVersion& v : radiance) put_radiance(w, v);
  w.put(fnv1a(w.data().data(), w.data().size()));
  write_file_atomically(path, w.data());
}

namespace {

// The header's keys and types, and the frame range the versions must lie in.
struct HeaderFacts {
  int first = 0, last = 0;
  uint64_t records = 0, radiance_records = 0;
  bool radiance = false;
  uint32_t bands = 0;
};

HeaderFacts check_header(const nlohmann::json& h, const std::string& file) {
  auto bad = [&](const std::string& key, const std::string& what) {
    throw InputError(file, "header /" + key, what);
  };
  if (!h.is_object()) bad("", "expected an object");
  auto need = [&](const char* key, auto is_type, const char* type) -> const nlohmann::json& {
    if (!h.contains(key)) bad(key, "missing");
    const nlohmann::json& v = h[key];
    if (!is_type(v)) bad(key, std::string("expected ") + type + ", got " + v.dump());
    return v;
  };
  auto is_string = [](const nlohmann::json& v) { return v.is_string(); };
  auto is_number = [](const nlohmann::json& v) {
    return v.is_number() && std::isfinite(v.get<double>());
  };
  auto is_count = [](const nlohmann::json& v) { return v.is_number_unsigned(); };
  auto is_int = [](const nlohmann::json& v) {
    return v.is_number_integer() && v.get<int64_t>() >= 0 && v.get<int64_t>() <= kMaxCacheFrame;
  };
  auto is_pair = [&](const nlohmann::json& v) {
    return v.is_array() && v.size() == 2 && is_int(v[0]) && is_int(v[1]);
  };
  need("scene", is_string, "a string");
  need("scene_hash", is_string, "a string");
  const auto& fr = need("frames", is_pair, "[first, last] frames in [0, 10000000]");
  need("a", is_number, "a number");
  need("a_t", is_number, "a number");
  need("delta_max", is_int, "an integer");
  need("resolution", is_pair, "[width, height]");
  HeaderFacts f;
  f.first = fr[0].get<int>();
  f.last = fr[1].get<int>();
  if (f.last < f.first) bad("frames", "last frame before the first");
  f.records = need("records", is_count, "a count").get<uint64_t>();
  f.radiance =
      need(
          "radiance", [](const nlohmann::json& v) { return v.is_boolean(); }, "true or false")
          .get<bool>();
  if (f.radiance) {
    need("rc_a", is_number, "a number");
    const auto& b = need("bands", is_int, "an integer");
    if (b.get<int>() < 1 || b.get<int>() > 16) bad("bands", "must be in [1, 16]");
    f.bands = b.get<uint32_t>();
    f.radiance_records = need("radiance_records", is_count, "a count").get<uint64_t>();
  }
  return f;
}

bool finite(const V3f& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool unit(const V3f& v) {
  return finite(v) && std::abs(v.length2() - 1.f) < 1e-3f;
}

// A version's life lies in the header's range; its values are finite; slots
// are below the count and never alive twice at once.
template <class V>
void check_lives(std::vector<V>& versions, const HeaderFacts& h, const std::string& file,
                 const char* kind) {
  std::vector<std::pair<uint32_t, size_t>> by_slot;
  by_slot.reserve(versions.size());
  for (size_t i = 0; i < versions.size(); ++i) {
    const V& v = versions[i];
    std::string where = std::string(kind) + " " + std::to_string(i);
    if (v.slot >= versions.size())
      throw InputError(file, where,
                       "slot " + std::to_string(v.slot) + " is not below the count " +
                           std::to_string(versions.size()));
    if (!(v.born < v.end) || v.born < h.first || int64_t(v.end) > int64_t(h.last) + 1)
      throw InputError(file, where,
                       "life " + std::to_string(v.born) + "-" + std::to_string(v.end) +
                           " is empty or outside the header's frames " + std::to_string(h.first) +
                           "-" + std::to_string(h.last));
    by_slot.emplace_back(v.slot, i);
  }
  std::sort(by_slot.begin(), by_slot.end(), [&](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first
                              : versions[a.second].born < versions[b.second].born;
  });
  for (size_t k = 1; k < by_slot.size(); ++k)
    if (by_slot[k].first == by_slot[k - 1].first &&
        versions[by_slot[k].second].born < versions[by_slot[k - 1].second].end)
      throw InputError(file, std::string(kind) + " " + std::to_string(by_slot[k].second),
                       "slot " + std::to_string(by_slot[k].first) + " is alive twice at frame " +
                           std::to_string(versions[by_slot[k].second].born));
}

void check_values(const RecordVersion& v, size_t i, const std::string& file) {
  const IrradianceRecord& r = v.record;
  bool ok = v.instance >= -1 && finite(r.p) && unit(r.n) && std::isfinite(r.R) && r.R > 0 &&
            finite(V3f(r.E.x, r.E.y, r.E.z)) && finite(V3f(v.gE.x, v.gE.y, v.gE.z));
  for (int c = 0; c < 3; ++c)
    ok = ok && finite(r.grad_r[c]) && finite(r.grad_p[c]) && finite(v.g_r[c]) && finite(v.g_p[c]);
  if (!ok)
    throw InputError(file, "record " + std::to_string(i),
                     "non-finite value, zero radius, a normal that is not unit or an instance "
                     "below -1");
}

void check_values(const RadianceVersion& v, size_t i, const std::string& file) {
  const RadianceRecord& r = v.record;
  bool ok = finite(r.p) && unit(r.n) && unit(r.t) && std::isfinite(r.R) && r.R > 0;
  for (const Color& c : r.lambda) ok = ok && finite(V3f(c.x, c.y, c.z));
  for (const V3f& g : r.grad) ok = ok && finite(g);
  for (const Color& c : v.g_lambda) ok = ok && finite(V3f(c.x, c.y, c.z));
  if (!ok)
    throw InputError(file, "radiance record " + std::to_string(i),
                     "non-finite value, zero radius or a frame that is not unit");
}

constexpr size_t kRecordBytes = 213;      // put_version's fixed layout
constexpr size_t kRadianceMinBytes = 58;  // put_radiance without coefficients

}  // namespace

CacheFileData read_cache_file(const std::string& path) {
  std::string d = read_input_file(path, kMaxBinaryFileBytes, "trc cache file");
  if (d.size() < 8 || d.compare(0, 8, kCacheMagic) != 0)
    throw InputError(path, "", "not a trc cache file");
  Reader rd(d, path);
  rd.bytes(8);
  uint32_t version = rd.get<uint32_t>();
  if (version != kCacheFileVersion)
    throw InputError(path, "",
                     "cache file version " + std::to_string(version) + ", this trc reads version " +
                         std::to_string(kCacheFileVersion));
  if (d.size() < 8 + 4 + 8 + 8 + 8) throw InputError(path, "", "truncated cache file");
  uint64_t stored;
  std::memcpy(&stored, d.data() + d.size() - 8, 8);
  if (stored != fnv1a(d.data(), d.size() - 8))
    throw InputError(path, "", "cache file is truncated or corrupt (checksum mismatch)");
  d.resize(d.size() - 8);  // the records end where the checksum starts
  CacheFileData out;
  uint64_t hl = rd.get<uint64_t>();
  if (hl > rd.remaining()) throw InputError(path, "", "truncated cache file (header)");
  std::string header = rd.bytes(size_t(hl));
  check_json_syntax(header, path + " (header)");
  out.header = nlohmann::json::parse(header);
  HeaderFacts facts = check_header(out.header, path);
  uint64_t n = rd.get<uint64_t>();
  if (n != facts.records)
    throw InputError(
        path, "", std::to_string(n) + " records, the header says " + std::to_string(facts.records));
  if (n > rd.remaining() / kRecordBytes)
    throw InputError(path, "",
                     std::to_string(n) + " records do not fit in the file's " +
                         std::to_string(rd.remaining()) + " remaining bytes");
  out.versions.reserve(size_t(n));
  for (uint64_t i = 0; i < n; ++i) {
    out.versions.push_back(get_version(rd));
    check_values(out.versions.back(), size_t(i), path);
  }
  check_lives(out.versions, facts, path, "record");
  uint64_t nr = rd.get<uint64_t>();
  if (nr != facts.radiance_records)
    throw InputError(path, "",
                     std::to_string(nr) + " radiance records, the header says " +
                         std::to_string(facts.radiance_records));
  if (nr > rd.remaining() / kRadianceMinBytes)
    throw InputError(path, "", std::to_string(nr) + " radiance records do not fit in the file");
  out.radiance.reserve(size_t(nr));
  for (uint64_t i = 0; i < nr; ++i) {
    out.radiance.push_back(get_radiance(rd, path, facts.bands));
    check_values(out.radiance.back(), size_t(i), path);
  }
  check_lives(out.radiance, facts, path, "radiance record");
  if (rd.remaining() != 0)
    throw InputError(path, "",
                     std::to_string(rd.remaining()) + " unexpected bytes after the records");
  return out;
}

}  // namespace trc
