// Leveled logging to stderr. Warnings can be deduplicated by key so that an
// unsupported glTF feature is reported once, not once per node.
#pragma once

#include <string>

namespace trc::log {

enum class Level { Debug = 0, Info = 1, Warn = 2, Error = 3, Quiet = 4 };

void set_level(Level level);
Level level();
void info(const std::string& msg);
void warn(const std::string& msg);
void error(const std::string& msg);
void debug(const std::string& msg);
// Warns the first time `key` is seen in this process; returns true when it printed.
bool warn_once(const std::string& key, const std::string& msg);
// Number of warnings printed so far (tests use it).
int warning_count();

}  // namespace trc::log
