// A shot split for a batch scheduler (pure: no Slurm, no files). Three
// stages, each a job script a user can read, edit or hand to another
// scheduler:
//   record  the temporal cache's record pass, writing a cache file; one job,
//           or for long shots one task per segment, each starting `overlap`
//           frames early so its records are warmed up at the seam;
//   shade   an array, one task per chunk of frames, each shading from its
//           segment's cache file with --resume (finished frames are skipped);
//   final   checks every frame exists, writes the report and the preview.
// A frame's pixels depend on the scene, the settings and its segment's cache
// file only, never on the chunk or node that shades it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace trc::farm {

struct FarmJob {
  std::string scene;    // the settings file (or glTF), absolute
  std::string workdir;  // where the jobs run (the submission's folder)
  std::string dir;      // farm folder: farm.json, jobs/, logs/, tasks/, cache/, report
  std::string trc;      // the trc binary the jobs run, absolute
  std::string output;   // frame path pattern, absolute ('#' run = frame number)
  bool preview = true;  // PNG previews beside the frames (the final job encodes them)
  double fps = 24;      // of the preview
  int first = 0, last = 0;
  int chunk = 10;       // frames per shading task
  int segment = 0;      // frames per record segment; 0 = one record job for the shot
  int overlap = 10;     // warm-up frames recorded before each segment but the first
  bool record = false;  // the integrator needs a record pass (trc, interpolated gradients)
  int cpus = 1;         // per shading task (its --threads)
  int record_cpus = 1;  // per record job
  std::string partition, time_limit;     // "" = the cluster's defaults
  std::vector<std::string> sbatch;       // extra sbatch options, written as #SBATCH lines
  std::vector<std::string> render_args;  // trc render flags every job gets
};

struct Segment {
  int id = 0;
  int first = 0, last = 0;  // frames shaded from its cache file
  int record_first = 0;     // its record pass starts here (first - overlap, within the shot)
  std::string cache;        // its cache file ("" without a record pass)
};

struct Chunk {
  int id = 0;
  int first = 0, last = 0;
  int segment = 0;  // chunks never straddle a seam
};

std::vector<Segment> segments(const FarmJob& job);
std::vector<Chunk> chunks(const FarmJob& job);

constexpr int kMaxFarmFrame = 10000000;  // as /frames/end

// Throws InputError (file "command line") on a job that cannot run: an empty
// or out-of-bounds frame range, chunk, segment, overlap or CPU count.
void validate(const FarmJob& job);

nlohmann::json to_json(const FarmJob& job);
// `file` names the JSON in errors; every field is checked (types, ranges, validate()).
FarmJob farm_job_from_json(const nlohmann::json& j, const std::string& file);

std::string record_script(const FarmJob& job);
std::string shade_script(const FarmJob& job);
std::string final_script(const FarmJob& job);

// "1,3-5,8" for an sbatch --array list.
std::string array_list(const std::vector<int>& ids);
// One word for bash, single-quoted where needed.
std::string shell_quote(const std::string& s);

// Paths inside the farm folder.
std::string script_path(const FarmJob& job, const std::string& stage);  // stage.sbatch
std::string marker_path(const FarmJob& job, const std::string& task, const std::string& kind);

}  // namespace trc::farm
