#include "renderer/farm/farm_job.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/scene/json_syntax.h"

namespace trc::farm {

std::vector<Segment> segments(const FarmJob& job) {
  std::vector<Segment> out;
  int len = job.segment > 0 ? job.segment : job.last - job.first + 1;
  int n = 0;
  for (int f = job.first; f <= job.last; f += len, ++n) {
    Segment s;
    s.id = n;
    s.first = f;
    s.last = std::min(job.last, f + len - 1);
    s.record_first = n == 0 ? f : std::max(job.first, f - job.overlap);
    if (job.record)
      s.cache = job.dir + "/cache/" +
                (job.segment > 0 ? "segment_" + std::to_string(n) : "records") + ".trccache";
    out.push_back(s);
  }
  return out;
}

std::vector<Chunk> chunks(const FarmJob& job) {
  std::vector<Chunk> out;
  for (const Segment& s : segments(job))
    for (int f = s.first; f <= s.last; f += job.chunk)
      out.push_back({int(out.size()), f, std::min(s.last, f + job.chunk - 1), s.id});
  return out;
}

void validate(const FarmJob& job) {
  auto bad = [](const std::string& flag, const std::string& what) {
    throw InputError("command line", flag, what);
  };
  // The same frame bound as /frames/start and /frames/end, so that no segment
  // or chunk arithmetic can overflow an int.
  constexpr int kMax = kMaxFarmFrame;
  if (job.first < 0 || job.last > kMax)
    bad("--frames", "frames must be in [0, " + std::to_string(kMax) + "]");
  if (job.last < job.first) bad("--frames", "the range is empty");
  if (job.chunk < 1 || job.chunk > kMax)
    bad("--chunk", "must be 1 to " + std::to_string(kMax) + " frames");
  if (job.segment < 0 || job.segment > kMax)
    bad("--segment",
        "must be 0 (one record job) or a number of frames up to " + std::to_string(kMax));
  if (job.overlap < 0 || job.overlap > kMax)
    bad("--overlap", "must be 0 to " + std::to_string(kMax) + " frames");
  if (job.segment > 0 && !job.record)
    bad("--segment", "only the trc integrator with interpolated gradients has a record pass");
  if (job.cpus < 1 || job.cpus > 4096) bad("--cpus", "must be 1 to 4096");
  if (job.record_cpus < 1 || job.record_cpus > 4096) bad("--record-cpus", "must be 1 to 4096");
}

nlohmann::json to_json(const FarmJob& j) {
  return {{"scene", j.scene},
          {"workdir", j.workdir},
          {"dir", j.dir},
          {"trc", j.trc},
          {"output", j.output},
          {"preview", j.preview},
          {"fps", j.fps},
          {"frames", {j.first, j.last}},
          {"chunk", j.chunk},
          {"segment", j.segment},
          {"overlap", j.overlap},
          {"record", j.record},
          {"cpus", j.cpus},
          {"record_cpus", j.record_cpus},
          {"partition", j.partition},
          {"time_limit", j.time_limit},
          {"sbatch", j.sbatch},
          {"render_args", j.render_args}};
}

FarmJob farm_job_from_json(const nlohmann::json& j, const std::string& file) {
  FarmJob f;
  if (!j.is_object()) throw InputError(file, "/job", "expected an object");
  // Integers must be integers that fit an int (a 2^64 - 1 chunk would wrap to -1).
  for (const char* key : {"chunk", "segment", "overlap", "cpus", "record_cpus"}) {
    const auto* v = j.contains(key) ? &j[key] : nullptr;
    if (!v || !is_int32(*v))
      throw InputError(file, std::string("/job/") + key, "expected an integer");
  }
  const auto fr = j.contains("frames") ? j["frames"] : nlohmann::json();
  if (!fr.is_array() || fr.size() != 2 || !fr[0].is_number_integer() ||
      !fr[1].is_number_integer() || fr[0].get<int64_t>() < 0 ||
      fr[1].get<int64_t>() > kMaxFarmFrame)
    throw InputError(file, "/job/frames",
                     "expected [first, last] in [0, " + std::to_string(kMaxFarmFrame) + "]");
  try {
    f.scene = j.at("scene");
    f.workdir = j.at("workdir");
    f.dir = j.at("dir");
    f.trc = j.at("trc");
    f.output = j.at("output");
    f.preview = j.at("preview");
    f.fps = j.at("fps");
    f.first = j.at("frames").at(0);
    f.last = j.at("frames").at(1);
    f.chunk = j.at("chunk");
    f.segment = j.at("segment");
    f.overlap = j.at("overlap");
    f.record = j.at("record");
    f.cpus = j.at("cpus");
    f.record_cpus = j.at("record_cpus");
    f.partition = j.at("partition");
    f.time_limit = j.at("time_limit");
    f.sbatch = j.at("sbatch").get<std::vector<std::string>>();
    f.render_args = j.at("render_args").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "/job", std::string("not a trc farm job: ") + e.what());
  }
  try {
    validate(f);
  } catch (const InputError& e) {
    throw InputError(file, "/job",
                     std::string("not a job trc farm would have written: ") + e.what());
  }
  return f;
}

std::string shell_quote(const std::string& s) {
  bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("/._-=+:,@%").find(c) != std::string::npos;
  });
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string array_list(const std::vector<int>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size();) {
    size_t k = i;
    while (k + 1 < ids.size() && ids[k + 1] == ids[k] + 1) ++k;
    if (!out.empty()) out += ",";
    out += std::to_string(ids[i]) + (k > i ? "-" + std::to_string(ids[k]) : "");
    i = k + 1;
  }
  return out;
}

std::string script_path(const FarmJob& job, const std::string& stage) {
  return job.dir + "/jobs/" + stage + ".sbatch";
}

std::string marker_path(const FarmJob& job, const std::string& task, const std::string& kind) {
  return job.dir + "/tasks/" + task + "." + kind;
}

namespace {

std::string header(const FarmJob& job, const std::string& stage, const std::string& what,
                   int cpus) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# trc farm, " << what << "\n"
    << "# Written by `trc farm submit`, which submits it with sbatch; it is plain bash, so it\n"
    << "# can be edited, run by hand (set SLURM_ARRAY_TASK_ID) or given to another scheduler.\n"
    << "#SBATCH --job-name=trc-" << stage << "\n"
    << "#SBATCH --output=" << job.dir << "/logs/" << stage << (stage == "final" ? ".%j" : ".%A_%a")
    << ".log\n"
    << "#SBATCH --cpus-per-task=" << cpus << "\n"
    << "#SBATCH --chdir=" << job.workdir << "\n";
  if (!job.partition.empty()) s << "#SBATCH --partition=" << job.partition << "\n";
  if (!job.time_limit.empty()) s << "#SBATCH --time=" << job.time_limit << "\n";
  for (const std::string& o : job.sbatch) s << "#SBATCH " << o << "\n";
  s << "set -u\n";
  return s.str();
}

// Markers in tasks/: NAME.started (start time, job), then NAME.ok (end time) or
// NAME.failed (why); `trc farm status` reads them with Slurm's queue.
std::string run_with_markers(const FarmJob& job, const std::string& name,
                             const std::string& command) {
  std::ostringstream s;
  std::string marks = shell_quote(job.dir + "/tasks");
  s << "marks=" << marks << "\n"
    << "mkdir -p \"$marks\"\n"
    << "rm -f \"$marks/" << name << ".ok\" \"$marks/" << name << ".failed\"\n"
    << "echo \"$(date +%s.%N) ${SLURM_JOB_ID:-} $(hostname)\" > \"$marks/" << name << ".started\"\n"
    << "trap 'echo \"killed by a signal\" > \"$marks/" << name << ".failed\"; exit 143' TERM INT\n"
    << command << "\n"
    << "rc=$?\n"
    << "if [ $rc -eq 0 ]; then date +%s.%N > \"$marks/" << name << ".ok\"; "
    << "else echo \"exit code $rc\" > \"$marks/" << name << ".failed\"; fi\n"
    << "exit $rc\n";
  return s.str();
}

std::string args_text(const FarmJob& job) {
  std::string out;
  for (const std::string& a : job.render_args) out += " " + shell_quote(a);
  return out;
}

std::string bash_array(const std::string& name, const std::vector<std::string>& v) {
  std::string out = name + "=(";
  for (const std::string& x : v) out += " " + shell_quote(x);
  return out + " )\n";
}

}  // namespace

std::string record_script(const FarmJob& job) {
  std::vector<std::string> firsts, lasts, caches;
  for (const Segment& s : segments(job)) {
    firsts.push_back(std::to_string(s.record_first));
    lasts.push_back(std::to_string(s.last));
    caches.push_back(s.cache);
  }
  std::string s =
      header(job, "record",
             "record pass of " + job.scene + ", frames " + std::to_string(job.first) + "-" +
                 std::to_string(job.last) + "; one array task per segment (its warm-up included)",
             job.record_cpus);
  s += "seg=${SLURM_ARRAY_TASK_ID:-0}\n" + bash_array("firsts", firsts) +
       bash_array("lasts", lasts) + bash_array("caches", caches);
  s += run_with_markers(job, "record_$seg",
                        shell_quote(job.trc) + " records " + shell_quote(job.scene) +
                            " --frames \"${firsts[$seg]}-${lasts[$seg]}\" --plain --threads "
                            "\"${SLURM_CPUS_PER_TASK:-" +
                            std::to_string(job.record_cpus) +
                            "}\" --set \"/trc/cache_file=${caches[$seg]}\"" + args_text(job));
  return s;
}

std::string shade_script(const FarmJob& job) {
  std::vector<std::string> firsts, lasts, caches;
  auto segs = segments(job);
  for (const Chunk& c : chunks(job)) {
    firsts.push_back(std::to_string(c.first));
    lasts.push_back(std::to_string(c.last));
    caches.push_back(segs[size_t(c.segment)].cache);
  }
  std::string s =
      header(job, "shade",
             "shading of " + job.scene + ", frames " + std::to_string(job.first) + "-" +
                 std::to_string(job.last) + "; one array task per chunk, finished frames skipped",
             job.cpus);
  s += "task=${SLURM_ARRAY_TASK_ID:?an array task: set SLURM_ARRAY_TASK_ID}\n" +
       bash_array("firsts", firsts) + bash_array("lasts", lasts);
  std::string cmd = shell_quote(job.trc) + " render " + shell_quote(job.scene) +
                    " --frames \"${firsts[$task]}-${lasts[$task]}\" --resume --plain --threads "
                    "\"${SLURM_CPUS_PER_TASK:-" +
                    std::to_string(job.cpus) + "}\"";
  if (job.record) {
    s += bash_array("caches", caches);
    cmd += " --cache \"${caches[$task]}\"";
  }
  s += run_with_markers(job, "shade_$task", cmd + args_text(job));
  return s;
}

std::string final_script(const FarmJob& job) {
  std::string s = header(
      job, "final", "final check of " + job.scene + ": every frame, the report, the preview", 1);
  s += run_with_markers(job, "final", shell_quote(job.trc) + " farm check " + shell_quote(job.dir));
  return s;
}

}  // namespace trc::farm
