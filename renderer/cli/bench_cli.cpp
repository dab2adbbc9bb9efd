#include "renderer/cli/bench_cli.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "renderer/bench/bench.h"
#include "renderer/bench/report.h"
#include "renderer/cli/args.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"

namespace trc {

int cmd_bench(const std::vector<std::string>& a) {
  BenchOptions o;
  bool preset_seen = false;
  for (size_t i = 1; i < a.size(); ++i) {
    auto value = [&]() -> std::string {
      if (i + 1 >= a.size()) bad_flag(a[i], "needs a value");
      return a[++i];
    };
    auto whole = [](const std::string& flag, const std::string& v) {
      return parse_whole(flag, v, 1);
    };
    const std::string& f = a[i];
    if (f == "--out")
      o.out = value();
    else if (f == "--refs")
      o.refs = value();
    else if (f == "--scenes-dir")
      o.scenes_dir = value();
    else if (f == "--scenes") {
      std::stringstream ss(value());
      std::string n;
      while (std::getline(ss, n, ',')) o.only.push_back(n);
    } else if (f == "--resolution") {
      std::string v = value();
      size_t x = v.find('x');
      if (x == std::string::npos) bad_flag(f, "expected WxH, got '" + v + "'");
      o.width = whole(f, v.substr(0, x));
      o.height = whole(f, v.substr(x + 1));
    } else if (f == "--frames") {
      std::string v = value();
      o.frames = whole(f, v);
    } else if (f == "--threads") {
      std::string v = value();
      o.threads = whole(f, v);
    } else if (!f.empty() && f[0] != '-' && !preset_seen) {
      o.preset = f;
      preset_seen = true;
    } else {
      bad_flag(f,
               "unknown flag (trc bench [quick|full] [--out DIR] [--refs DIR] [--scenes a,b] "
               "[--scenes-dir DIR] "
               "[--resolution WxH] [--frames N] [--threads N])");
    }
  }
  bench_preset(o.preset);  // an unknown preset fails before any work
  nlohmann::json s = run_bench(o);
  write_report(s, o.out);
  std::printf("%s\n", markdown_tables(s).c_str());
  log::info("summary " + o.out + "/summary.json, report " + o.out + "/report.html");
  return 0;
}

int cmd_report(const std::vector<std::string>& a) {
  if (a.size() != 2)
    throw InputError("command line", "", "usage: trc report DIR (a trc bench output folder)");
  std::string file = a[1] + "/summary.json";
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot read (run trc bench --out " + a[1] + " first)");
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  }
  if (!s.contains("table2") || !s.contains("preset"))
    throw InputError(file, "/table2", "not a trc bench summary");
  write_report(s, a[1]);
  log::info("wrote " + a[1] + "/report.html");
  return 0;
}

}  // namespace trc
