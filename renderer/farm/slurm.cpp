#include "renderer/farm/slurm.h"

#include <sys/wait.h>

#include <cstdio>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/farm/farm_job.h"

namespace trc::farm::slurm {
namespace {

// Runs a command (words quoted for the shell), stdout and stderr together.
int run(const std::vector<std::string>& words, std::string& out) {
  std::string cmd;
  for (const std::string& w : words) cmd += shell_quote(w) + " ";
  cmd += "2>&1";
  out.clear();
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int rc = pclose(p);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ",") + s;
  return out;
}

}  // namespace

bool available() {
  std::string out;
  return run({"sh", "-c", "command -v sbatch"}, out) == 0;
}

std::string submit(const std::string& script, const std::vector<std::string>& options) {
  std::vector<std::string> words = {"sbatch", "--parsable"};
  words.insert(words.end(), options.begin(), options.end());
  words.push_back(script);
  std::string out;
  int rc = run(words, out);
  out = trim(out);
  // --parsable prints "id" or "id;cluster"; warnings may come first.
  std::string last = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
  std::string id = last.substr(0, last.find(';'));
  bool numeric = !id.empty() && id.find_first_not_of("0123456789") == std::string::npos;
  if (rc != 0 || !numeric)
    throw RenderError("sbatch refused " + script + ": " + (out.empty() ? "no output" : out));
  return id;
}

std::vector<QueuedTask> queue(const std::vector<std::string>& jobs) {
  std::vector<QueuedTask> out;
  if (jobs.empty()) return out;
  std::string text;
  // Without -j the whole queue is listed and filtered here: squeue -j fails
  // outright when any of the ids has been purged.
  if (run({"squeue", "-h", "-r", "-o", "%i|%T|%r"}, text) != 0)
    throw RenderError("squeue failed: " + trim(text));
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    size_t a = line.find('|'), b = line.find('|', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    std::string id = line.substr(0, a);
    QueuedTask t;
    size_t u = id.find('_');
    t.job = id.substr(0, u);
    if (u != std::string::npos) {
      try {
        t.task = std::stoi(id.substr(u + 1));
      } catch (const std::exception&) {
        continue;  // "[2-5]": squeue -r expands these, so only in odd states
      }
    }
    t.state = line.substr(a + 1, b - a - 1);
    t.reason = line.substr(b + 1);
    for (const std::string& j : jobs)
      if (j == t.job) out.push_back(t);
  }
  return out;
}

std::pair<std::string, std::string> job_state(const std::string& job) {
  std::string text;
  if (run({"scontrol", "-o", "show", "job", job}, text) != 0) return {"", ""};
  auto field = [&](const std::string& key) {
    size_t p = text.find(" " + key + "=");
    if (p == std::string::npos) return std::string();
    p += key.size() + 2;
    return text.substr(p, text.find_first_of(" \n", p) - p);
  };
  return {field("JobState"), field("Reason")};
}

void cancel(const std::vector<std::string>& jobs) {
  if (jobs.empty()) return;
  std::string out;
  if (run({"scancel", join(jobs)}, out) != 0) throw RenderError("scancel failed: " + trim(out));
}

}  // namespace trc::farm::slurm
