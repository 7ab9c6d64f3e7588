#pragma once
// Checkpoints of learners (design.md §7): the configuration and every store's full contents, so
// learning resumes exactly where it stopped (the same verdicts after a resume as without a stop).
//
// File layout: one header line "rapidadapt-model <version> <type> <payload bytes> <crc32 hex>\n",
// then the payload, a JSON document. save_model writes atomically (a temporary file in the same
// folder, fsync, rename, fsync of the folder): a crash mid-write leaves the previous checkpoint as
// it was. load_model refuses a truncated, corrupted, wrong-version or wrong-type file with a
// CheckpointError that says which, and never half-loads.
#include <memory>
#include <stdexcept>
#include <string>

#include "rapidadapt/learning/learner.hpp"
#include "rapidadapt/learning/policy_learner.hpp"
#include "rapidadapt/learning/preference_learner.hpp"

namespace rapidadapt {

inline constexpr int kCheckpointVersion = 1;
// read_file refuses larger files (and anything but a regular file: a FIFO does not block).
inline constexpr std::size_t kMaxCheckpointBytes = std::size_t(2) << 30;

// The file's contents are not a valid checkpoint (or not of the expected type).
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The file could not be read or written (missing, permissions, disk full).
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The sealed document of any learner: its type_name() as the type, its checkpoint_payload().
std::string checkpoint_text(const Learner& learner);
// Rebuilds the learner a checkpoint_text() holds; the types known are the library's learners
// (PreferenceLearner, PolicyLearner). Throws CheckpointError naming what is wrong.
std::unique_ptr<Learner> learner_from_checkpoint(const std::string& text, const std::string& origin = "checkpoint");

void save_model(const Learner& learner, const std::string& path);
std::unique_ptr<Learner> load_model(const std::string& path);
PreferenceLearner load_preference_learner(const std::string& path);
PolicyLearner load_policy_learner(const std::string& path);

// The sealed-document layer under checkpoints: a header line naming the type, the payload size and
// its CRC-32, then the payload. open_document verifies all of it (CheckpointError) and returns
// (type, payload).
std::string seal_document(const std::string& type, const std::string& payload);
std::pair<std::string, std::string> open_document(const std::string& text, const std::string& origin);
std::string read_file(const std::string& path);  // FileError when it cannot be read or is not a regular file

// Writes `contents` to `path` atomically (temporary file, fsync, rename). Throws FileError, also
// before writing anything when path exists and is not a regular file (a device, a FIFO, a folder)
// or its folder is missing or read-only.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace rapidadapt
