#include "renderer/cli/farm_cli.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cache/cache_file.h"
#include "renderer/cli/args.h"
#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/core/html.h"
#include "renderer/core/log.h"
#include "renderer/farm/farm_job.h"
#include "renderer/farm/slurm.h"
#include "renderer/film/image_io.h"
#include "renderer/film/video.h"
#include "renderer/render/job.h"
#include "renderer/scene/json_syntax.h"

namespace trc {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace farm;

namespace {

const char* kFarmUsage = R"(usage:
  trc farm submit SCENE [farm flags] [render flags]
      record pass (one job, or one task per segment), then a shading array
      (one task per chunk, afterok), then a final check job (afterok); job
      scripts in DIR/jobs. Submitting the same job again skips what is done.
        --frames A-B        the shot (default: the settings' range)
        --chunk N           frames per shading task (10)
        --segment N         frames per record-pass segment (0: one record job)
        --overlap N         warm-up frames recorded before each later segment (10)
        --dir DIR           farm folder (default: 'farm' beside the frames)
        --cpus N            CPUs (threads) per shading task (1)
        --record-cpus N     CPUs per record job (as --cpus)
        --partition P, --time T, --sbatch OPTION (repeatable): sbatch options
        --dry-run           write the scripts and farm.json, submit nothing
      render flags: as trc render, but --resume, --cache and --threads are the farm's
  trc farm status DIR [--json]   progress from Slurm and from the frames on disk
  trc farm check DIR             every frame there? writes DIR/report.html, report.json
                                 and DIR/preview.mp4 (ffmpeg); exit 1 when frames are missing
  trc farm cancel DIR            scancel the jobs of the last submission
)";

std::string slurp(const std::string& path) {
  try {
    return read_input_file(path, kMaxJsonFileBytes, "farm file");
  } catch (const InputError&) {
    return "";
  }
}

std::string farm_file(const std::string& dir) {
  return dir + "/farm.json";
}

// farm.json, every field the commands read checked: an object with a job
// and a list of submissions, each stage an object with an optional Slurm job
// id (a string) and, for record and shade, the task ids it submitted.
json load_farm(const std::string& dir) {
  std::string file = farm_file(dir);
  if (!fs::exists(file)) throw InputError(file, "", "no farm job here (trc farm submit writes it)");
  std::string text = read_input_file(file, kMaxJsonFileBytes, "farm file");
  check_json_syntax(text, file);
  json state = json::parse(text);
  auto bad = [&](const std::string& where, const std::string& what) {
    throw InputError(file, where, what);
  };
  if (!state.is_object() || !state.contains("job")) bad("/job", "missing");
  if (!state.contains("submissions") || !state["submissions"].is_array())
    bad("/submissions", "expected an array");
  for (size_t i = 0; i < state["submissions"].size(); ++i) {
    const json& sub = state["submissions"][i];
    std::string w = "/submissions/" + std::to_string(i);
    if (!sub.is_object()) bad(w, "expected an object");
    if (sub.contains("time") && !sub["time"].is_string()) bad(w + "/time", "expected a string");
    for (const char* stage : {"record", "shade", "final"}) {
      if (!sub.contains(stage)) continue;
      const json& st = sub[stage];
      std::string sw = w + "/" + stage;
      if (!st.is_object()) bad(sw, "expected an object");
      if (st.contains("job") && !st["job"].is_string())
        bad(sw + "/job", "expected a Slurm job id (a string)");
      if (std::string(stage) == "final") continue;
      if (!st.contains("tasks") || !st["tasks"].is_array())
        bad(sw + "/tasks", "expected an array of task ids");
      for (const json& t : st["tasks"])
        if (!t.is_number_integer() || t.get<int64_t>() < 0 || t.get<int64_t>() > kMaxFarmFrame)
          bad(sw + "/tasks", "expected task ids (integers >= 0)");
    }
  }
  return state;
}

std::string now_text() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string abs_path(const std::string& p) {
  return fs::absolute(p).lexically_normal().string();
}

std::string self_binary() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RenderError("cannot find the trc binary (/proc/self/exe)");
  return p.string();
}

// Whether a segment's cache file is there and whole; why not otherwise.
bool cache_ok(const Segment& s, std::string& why) {
  if (!fs::exists(s.cache)) {
    why = "missing";
    return false;
  }
  try {
    CacheFileData d = read_cache_file(s.cache);
    auto fr = d.header.at("frames");
    if (fr.at(0).get<int>() != s.record_first || fr.at(1).get<int>() != s.last) {
      why = "covers other frames";
      return false;
    }
  } catch (const std::exception& e) {
    why = e.what();
    return false;
  }
  return true;
}

std::vector<int> missing_frames(const FarmJob& job, int first, int last) {
  std::vector<int> out;
  for (int f = first; f <= last; ++f)
    if (!fs::exists(pattern_path(job.output, f))) out.push_back(f);
  return out;
}

std::string range_text(const std::vector<int>& frames) {
  std::string s = array_list(frames);
  return s.size() > 200 ? s.substr(0, 200) + "..." : s;
}

// ---- submit -------------------------------------------------------------------------

const std::set<std::string> kValueFlags = {"--integrator", "--gather", "--spp", "--resolution",
                                           "--output",     "--seed",   "--set"};

int farm_submit(const std::vector<std::string>& a) {
  if (a.size() < 3) throw InputError("command line", "", kFarmUsage);
  FarmJob job;
  std::string frames, dir;
  bool dry = false;
  std::vector<std::string> render = {"render"};
  auto value = [&](size_t& i) -> std::string {
    if (i + 1 >= a.size()) bad_flag(a[i], "needs a value");
    return a[++i];
  };
  auto number = [&](size_t& i) {
    const std::string& f = a[i];
    return parse_whole(f, value(i));
  };

  bool record_cpus_set = false;
  for (size_t i = 2; i < a.size(); ++i) {
    const std::string& f = a[i];
    if (f == "--frames")
      frames = value(i);
    else if (f == "--chunk")
      job.chunk = number(i);
    else if (f == "--segment")
      job.segment = number(i);
    else if (f == "--overlap")
      job.overlap = number(i);
    else if (f == "--dir")
      dir = value(i);
    else if (f == "--cpus")
      job.cpus = number(i);
    else if (f == "--record-cpus")
      job.record_cpus = number(i), record_cpus_set = true;
    else if (f == "--partition")
      job.partition = value(i);
    else if (f == "--time")
      job.time_limit = value(i);
    else if (f == "--sbatch")
      job.sbatch.push_back(value(i));
    else if (f == "--dry-run")
      dry = true;
    else if (f == "--resume" || f == "--cache" || f == "--threads")
      bad_flag(f, "set by the farm for each job (see trc farm)");
    else {
      render.push_back(f);
      if (kValueFlags.count(f)) render.push_back(value(i));
      if (f == "--set") {
        const std::string& v = render.back();
        for (const char* own :
             {"/frames/", "/output/resume", "/trc/cache_in", "/trc/cache_file", "/threads"})
          if (v.rfind(own, 0) == 0)
            bad_flag(f, std::string(own) + " is set by the farm for each job");
      }
    }
  }
  if (!record_cpus_set) job.record_cpus = job.cpus;
  // The settings as every job will see them.
  std::vector<std::string> check = render;
  if (!frames.empty()) check.insert(check.end(), {"--frames", frames});
  RenderArgs args = parse_render_args(check, 1);
  Settings settings = make_settings(args);
  Job rj = Job::from(settings);
  job.scene = abs_path(args.scene);
  job.workdir = fs::current_path().string();
  job.trc = self_binary();
  job.output = abs_path(rj.output);
  job.preview = rj.preview;
  job.fps = rj.fps;
  job.first = rj.frame_start;
  job.last = rj.frame_end;
  job.record = settings.get_string("/integrator") == "trc" &&
               settings.get_string("/trc/gradients") == "interpolated";
  job.dir = abs_path(dir.empty() ? (fs::path(job.output).parent_path() / "farm").string() : dir);
  // Every job gets the same flags; paths made absolute so any node finds them.
  bool scene_seen = false;
  for (size_t i = 1; i < render.size(); ++i) {
    if (render[i] == "--output") {
      ++i;
      continue;
    }
    if (kValueFlags.count(render[i])) {
      job.render_args.insert(job.render_args.end(), {render[i], render[i + 1]});
      ++i;
      continue;
    }
    if (!scene_seen && render[i].rfind("--", 0) != 0) {
      scene_seen = true;  // the scene goes first in every job's command
      continue;
    }
    job.render_args.push_back(render[i]);
  }
  job.render_args.insert(job.render_args.end(), {"--output", job.output});
  validate(job);
  for (const std::string* p : {&job.dir, &job.workdir, &job.output})
    if (p->find_first_of(" \t\n'\"") != std::string::npos)
      throw InputError("command line", "--dir",
                       "farm paths cannot hold spaces or quotes (#SBATCH lines): " + *p);

  // The same job again resumes; another job in this folder is refused.
  json state = {{"job", to_json(job)}, {"submissions", json::array()}};
  if (fs::exists(farm_file(job.dir))) {
    json old = load_farm(job.dir);
    if (old.value("job", json()) != state["job"]) {
      std::string key;
      for (auto& [k, v] : state["job"].items())
        if (!old["job"].contains(k) || old["job"][k] != v) key = k;
      throw InputError(
          farm_file(job.dir), "/job/" + key,
          "this farm folder holds another job (its " + key + " differs); use another --dir");
    }
    state["submissions"] = old["submissions"];
    if (!state["submissions"].empty() && !dry) {
      std::vector<std::string> ids;
      for (const char* stage : {"record", "shade", "final"})
        if (auto& s = state["submissions"].back()[stage]; s.contains("job"))
          ids.push_back(s["job"]);
      auto q = slurm::queue(ids);
      if (!q.empty())
        throw InputError(farm_file(job.dir), "/submissions",
                         "the last submission is still queued (job " + q.front().job + " " +
                             q.front().state + "); wait, or trc farm cancel " + job.dir);
    }
  }
  for (const char* stage : {"record", "shade", "final"}) {
    std::string path = script_path(job, stage);
    write_text_file(path, stage == std::string("record")  ? record_script(job)
                          : stage == std::string("shade") ? shade_script(job)
                                                          : final_script(job));
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add);
  }
  fs::create_directories(job.dir + "/logs");

  // What is left to do.
  std::vector<int> record_tasks, shade_tasks;
  std::set<int> rerecorded;
  if (job.record)
    for (const Segment& s : segments(job)) {
      std::string why;
      if (missing_frames(job, s.first, s.last).empty() || cache_ok(s, why)) continue;
      if (why != "missing")
        log::warn("cache file " + s.cache + " is not used (" + why +
                  "): its record pass runs again");
      record_tasks.push_back(s.id);
      rerecorded.insert(s.id);
    }
  for (const Chunk& c : chunks(job))
    if (!missing_frames(job, c.first, c.last).empty()) shade_tasks.push_back(c.id);

  json sub = {{"time", now_text()}};
  auto opts = [&](const std::string& stage, const std::string& after,
                  const std::vector<int>& tasks) {
    std::vector<std::string> o;
    if (!tasks.empty()) o.push_back("--array=" + array_list(tasks));
    if (!after.empty())
      o.insert(o.end(), {"--dependency=afterok:" + after, "--kill-on-invalid-dep=yes"});
    std::string cmd = "sbatch";
    for (const std::string& x : o) cmd += " " + x;
    log::info((dry ? "would run: " : "") + cmd + " " + script_path(job, stage));
    return o;
  };
  std::string after;
  if (!record_tasks.empty()) {
    auto o = opts("record", "", record_tasks);
    sub["record"] = {{"tasks", record_tasks}};
    after = dry ? "RECORD_JOB" : slurm::submit(script_path(job, "record"), o);
    if (!dry) sub["record"]["job"] = after;
  }
  if (!shade_tasks.empty()) {
    auto o = opts("shade", after, shade_tasks);
    sub["shade"] = {{"tasks", shade_tasks}};
    after = dry ? "SHADE_JOB" : slurm::submit(script_path(job, "shade"), o);
    if (!dry) sub["shade"]["job"] = after;
  }
  {
    auto o = opts("final", after, {});
    sub["final"] = json::object();
    if (!dry) sub["final"]["job"] = slurm::submit(script_path(job, "final"), o);
  }
  if (!dry) state["submissions"].push_back(sub);
  write_text_file(farm_file(job.dir), state.dump(2) + "\n");
  int frames_total = job.last - job.first + 1;
  log::info(std::string(dry ? "planned: " : "submitted: ") + std::to_string(record_tasks.size()) +
            " record task(s), " + std::to_string(shade_tasks.size()) + " of " +
            std::to_string(chunks(job).size()) + " shading tasks (" +
            std::to_string(frames_total - int(missing_frames(job, job.first, job.last).size())) +
            " of " + std::to_string(frames_total) +
            " frames already done), final check; farm folder " + job.dir);
  if (!dry)
    std::printf("record %s shade %s final %s\n",
                sub.value("record", json::object()).value("job", "-").c_str(),
                sub.value("shade", json::object()).value("job", "-").c_str(),
                sub["final"]["job"].get<std::string>().c_str());
  return 0;
}

// ---- status -------------------------------------------------------------------------

struct TaskView {
  std::string name;   // "shade 3"
  std::string state;  // done, running, pending (reason), failed (why), not submitted, did not run
  std::string log;
  int first = 0, last = 0;
};

std::string log_path(const FarmJob& job, const std::string& stage, const std::string& id,
                     int task) {
  return job.dir + "/logs/" + stage + "." + id + (task < 0 ? "" : "_" + std::to_string(task)) +
         ".log";
}

std::vector<TaskView> task_views(const FarmJob& job, const json& sub) {
  std::vector<std::string> ids;
  for (const char* stage : {"record", "shade", "final"})
    if (sub.contains(stage) && sub[stage].contains("job")) ids.push_back(sub[stage]["job"]);
  std::vector<slurm::QueuedTask> queued;
  try {
    queued = slurm::queue(ids);
  } catch (const std::exception& e) {  // the frames on disk still tell most of it
    log::warn(std::string("Slurm's queue is not readable here: ") + e.what());
  }
  auto in_queue = [&](const std::string& stage, int task) -> const slurm::QueuedTask* {
    if (!sub.contains(stage) || !sub[stage].contains("job")) return nullptr;
    for (const auto& q : queued)
      if (q.job == sub[stage]["job"] && q.task == task) return &q;
    return nullptr;
  };
  auto submitted = [&](const std::string& stage, int task) {
    if (!sub.contains(stage)) return false;
    if (task < 0) return true;
    if (!sub[stage].contains("tasks")) return false;
    for (const json& t : sub[stage]["tasks"])
      if (t.get<int>() == task) return true;
    return false;
  };
  auto view = [&](const std::string& stage, int task, const std::string& marker, bool finished) {
    TaskView v;
    v.name = stage + (task >= 0 ? " " + std::to_string(task) : "");
    std::string id = sub.contains(stage) ? sub[stage].value("job", "") : "";
    int slurm_task = stage == "final" ? -1 : task;
    if (!id.empty()) v.log = log_path(job, stage, id, slurm_task);
    if (finished) {
      v.state = "done";
    } else if (!submitted(stage, task)) {
      v.state = "not submitted";
    } else if (const auto* q = in_queue(stage, slurm_task)) {
      v.state = q->state == "PENDING" ? "pending (" + q->reason + ")" : "running";
      if (q->state != "PENDING" && q->state != "RUNNING") v.state = q->state;
    } else if (fs::exists(marker_path(job, marker, "failed"))) {
      std::string why = slurp(marker_path(job, marker, "failed"));
      while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
      v.state = "failed (" + why + ")";
    } else if (fs::exists(marker_path(job, marker, "ok"))) {
      v.state = stage == "final" ? "done" : "failed (finished, but its frames are missing)";
    } else if (fs::exists(marker_path(job, marker, "started"))) {
      v.state = "failed (stopped without finishing: killed, or its node was lost)";
    } else {
      auto [st, why] = id.empty() ? std::pair<std::string, std::string>() : slurm::job_state(id);
      v.state = "did not run" + (st.empty() ? std::string() : " (" + st + ", " + why + ")");
    }
    return v;
  };
  std::vector<TaskView> out;
  if (job.record)
    for (const Segment& s : segments(job)) {
      std::string why;
      TaskView v = view("record", s.id, "record_" + std::to_string(s.id), cache_ok(s, why));
      v.first = s.record_first;
      v.last = s.last;
      out.push_back(v);
    }
  for (const Chunk& c : chunks(job)) {
    TaskView v = view("shade", c.id, "shade_" + std::to_string(c.id),
                      missing_frames(job, c.first, c.last).empty());
    v.first = c.first;
    v.last = c.last;
    out.push_back(v);
  }
  TaskView f = view("final", -1, "final", fs::exists(marker_path(job, "final", "ok")));
  f.first = job.first;
  f.last = job.last;
  out.push_back(f);
  return out;
}

int farm_status(const std::vector<std::string>& a) {
  if (a.size() < 3 || a.size() > 4 || (a.size() == 4 && a[3] != "--json"))
    throw InputError("command line", "", "usage: trc farm status DIR [--json]");
  json state = load_farm(a[2]);
  FarmJob job = farm_job_from_json(state["job"], farm_file(a[2]));
  json sub = state["submissions"].empty() ? json::object() : state["submissions"].back();
  auto views = task_views(job, sub);
  auto missing = missing_frames(job, job.first, job.last);
  int total = job.last - job.first + 1;
  if (a.size() == 4) {
    json j = {{"frames_total", total},
              {"frames_done", total - int(missing.size())},
              {"missing", missing},
              {"tasks", json::array()}};
    for (const TaskView& v : views)
      j["tasks"].push_back(
          {{"task", v.name}, {"frames", {v.first, v.last}}, {"state", v.state}, {"log", v.log}});
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("farm      %s\nscene     %s\nframes    %d of %d on disk (%d-%d)%s%s\n",
              job.dir.c_str(), job.scene.c_str(), total - int(missing.size()), total, job.first,
              job.last, missing.empty() ? "" : ", missing ", range_text(missing).c_str());
  std::printf("submitted %zu time(s)%s\n", state["submissions"].size(),
              sub.contains("time") ? (", last at " + sub["time"].get<std::string>()).c_str() : "");
  std::map<std::string, int> counts;
  for (const TaskView& v : views) {
    counts[v.state.substr(0, v.state.find(' '))]++;
    if (v.state == "done" && v.name != "final") continue;
    std::printf("  %-9s frames %d-%d: %s%s%s\n", v.name.c_str(), v.first, v.last, v.state.c_str(),
                v.log.empty() ? "" : "; log ", v.log.c_str());
  }
  std::printf("tasks    ");
  for (const auto& [k, n] : counts) std::printf(" %s %d", k.c_str(), n);
  std::printf("\n");
  return 0;
}

// ---- check (the final job) ----------------------------------------------------------

double marker_time(const std::string& path) {
  std::istringstream in(slurp(path));
  double t = 0;
  in >> t;
  return t;
}

int farm_check(const std::vector<std::string>& a) {
  if (a.size() != 3) throw InputError("command line", "", "usage: trc farm check DIR");
  json state = load_farm(a[2]);
  FarmJob job = farm_job_from_json(state["job"], farm_file(a[2]));
  auto missing = missing_frames(job, job.first, job.last);
  std::vector<std::string> unreadable;
  double frame_seconds = 0;
  std::map<int, double> seconds_of;
  for (int f = job.first; f <= job.last; ++f) {
    std::string p = pattern_path(job.output, f);
    if (!fs::exists(p)) continue;
    try {
      ImageData d = read_image(p);
      auto it = d.attributes.find("trc/render_seconds");
      seconds_of[f] = it == d.attributes.end() ? 0 : std::stod(it->second);
      frame_seconds += seconds_of[f];
    } catch (const std::exception& e) {
      unreadable.push_back(p + ": " + e.what());
    }
  }
  json tasks = json::array();
  double first_start = 0, last_end = 0;
  for (const Chunk& c : chunks(job)) {
    std::string m = "shade_" + std::to_string(c.id);
    json t = {{"task", c.id}, {"frames", {c.first, c.last}}};
    if (fs::exists(marker_path(job, m, "started")) && fs::exists(marker_path(job, m, "ok"))) {
      double s = marker_time(marker_path(job, m, "started")),
             e = marker_time(marker_path(job, m, "ok"));
      double fsec = 0;
      for (int f = c.first; f <= c.last; ++f) fsec += seconds_of.count(f) ? seconds_of[f] : 0;
      t["start"] = s;
      t["seconds"] = e - s;
      t["frame_seconds"] = fsec;
      t["overhead_seconds"] = e - s - fsec;  // process start, scene and cache loading
      first_start = first_start == 0 ? s : std::min(first_start, s);
      last_end = std::max(last_end, e);
    }
    tasks.push_back(t);
  }
  // The preview: the PNGs through ffmpeg, when both are there.
  std::string preview_note;
  if (!job.preview) {
    preview_note = "no PNG previews (/output/preview is false): no MP4 preview";
  } else if (!video_encoder_available()) {
    preview_note =
        "ffmpeg not found on this machine (Debian: apt-get install ffmpeg): no MP4 preview";
  } else if (missing.empty()) {
    std::string png = job.output.substr(0, job.output.size() - 4) + ".png";  // as Job::preview_path
    preview_note =
        encode_mp4(png, job.first, job.last - job.first + 1, job.fps, 1, job.dir + "/preview.mp4")
            ? "preview.mp4"
            : "ffmpeg failed to encode the previews";
  } else {
    preview_note = "frames are missing: no MP4 preview";
  }
  int total = job.last - job.first + 1;
  json report = {{"scene", job.scene},
                 {"frames", {job.first, job.last}},
                 {"frames_total", total},
                 {"frames_done", total - int(missing.size())},
                 {"missing", missing},
                 {"unreadable", unreadable},
                 {"frame_seconds", frame_seconds},
                 {"shading_wall_seconds", last_end - first_start},
                 {"tasks", tasks},
                 {"preview", preview_note},
                 {"submissions", state["submissions"].size()}};
  write_text_file(job.dir + "/report.json", report.dump(2) + "\n");
  std::ostringstream h;
  h << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>trc farm "
       "report</title></head><body>\n"
    << "<h1>trc farm: " << html_escape(fs::path(job.scene).filename().string()) << "</h1>\n"
    << "<p>frames " << job.first << "-" << job.last << ": " << (total - int(missing.size()))
    << " of " << total << " on disk" << (missing.empty() ? "" : ", missing " + range_text(missing))
    << "</p>\n"
    << "<p>preview: "
    << (preview_note == "preview.mp4" ? "<video src=\"preview.mp4\" controls loop></video>"
                                      : html_escape(preview_note))
    << "</p>\n<table border=\"1\"><tr><th>task</th><th>frames</th><th>seconds</th><th>frame "
       "seconds</th>"
    << "<th>overhead</th></tr>\n";
  for (const json& t : tasks)
    h << "<tr><td>" << t["task"] << "</td><td>" << t["frames"][0] << "-" << t["frames"][1]
      << "</td><td>" << (t.contains("seconds") ? t["seconds"].dump() : "-") << "</td><td>"
      << (t.contains("frame_seconds") ? t["frame_seconds"].dump() : "-") << "</td><td>"
      << (t.contains("overhead_seconds") ? t["overhead_seconds"].dump() : "-") << "</td></tr>\n";
  h << "</table>\n</body></html>\n";
  write_text_file(job.dir + "/report.html", h.str());
  if (!unreadable.empty()) log::error("unreadable frames: " + unreadable.front());
  if (!missing.empty()) {
    log::error(std::to_string(missing.size()) + " frame(s) missing: " + range_text(missing) +
               " (first: " + pattern_path(job.output, missing.front()) + ")");
    return 1;
  }
  if (!unreadable.empty()) return 1;
  log::info("all " + std::to_string(total) + " frames present; report " + job.dir +
            "/report.html; " + preview_note);
  return 0;
}

int farm_cancel(const std::vector<std::string>& a) {
  if (a.size() != 3) throw InputError("command line", "", "usage: trc farm cancel DIR");
  json state = load_farm(a[2]);
  if (state["submissions"].empty()) return 0;
  std::vector<std::string> ids;
  for (const char* stage : {"record", "shade", "final"})
    if (auto& s = state["submissions"].back()[stage]; s.contains("job")) ids.push_back(s["job"]);
  slurm::cancel(ids);
  log::info("cancelled jobs of the last submission");
  return 0;
}

}  // namespace

int cmd_farm(const std::vector<std::string>& a) {
  if (a.size() < 2 || a[1] == "--help") {
    std::printf("%s", kFarmUsage);
    return a.size() < 2 ? 2 : 0;
  }
  if (a[1] == "submit") return farm_submit(a);
  if (a[1] == "status") return farm_status(a);
  if (a[1] == "check") return farm_check(a);
  if (a[1] == "cancel") return farm_cancel(a);
  throw InputError("command line", a[1], "unknown farm command (see trc farm --help)");
}

}  // namespace trc
