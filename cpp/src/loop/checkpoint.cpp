#include "rapidadapt/loop/checkpoint.hpp"
#include "rapidadapt/learning/state_learner.hpp"
#include "rapidadapt/common/input_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <boost/crc.hpp>
#include <nlohmann/json.hpp>


namespace rapidadapt {
namespace {

using nlohmann::json;

const char* const kMagic = "rapidadapt-model";

std::uint32_t crc32(const std::string& bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

}  // namespace

std::string seal_document(const std::string& type, const std::string& payload) {
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", crc32(payload));
  return std::string(kMagic) + " " + std::to_string(kCheckpointVersion) + " " + type + " " +
         std::to_string(payload.size()) + " " + crc + "\n" + payload;
}

std::pair<std::string, std::string> open_document(const std::string& text, const std::string& origin) {
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos || text.compare(0, std::strlen(kMagic), kMagic) != 0) {
    throw CheckpointError(origin + " is not a rapidadapt model checkpoint (no '" + kMagic + "' header)");
  }
  std::istringstream header(text.substr(0, eol));
  std::string magic, type, crc_hex;
  int version = 0;
  std::size_t size = 0;
  if (!(header >> magic >> version >> type >> size >> crc_hex)) {
    throw CheckpointError(origin + ": the checkpoint header is malformed");
  }
  if (version != kCheckpointVersion) {
    throw CheckpointError(origin + " has checkpoint version " + std::to_string(version) + "; this build reads version " +
                          std::to_string(kCheckpointVersion));
  }
  std::string payload = text.substr(eol + 1);
  if (payload.size() != size) {
    throw CheckpointError(origin + " is truncated or padded: the header promises " + std::to_string(size) +
                          " payload bytes, the file holds " + std::to_string(payload.size()));
  }
  char actual[16];
  std::snprintf(actual, sizeof actual, "%08x", crc32(payload));
  if (crc_hex != actual) {
    throw CheckpointError(origin + " is corrupted: checksum " + std::string(actual) + " does not match the header's " + crc_hex);
  }
  return {type, payload};
}

std::string read_file(const std::string& path) {
  const InputFile file = read_input_file(path, kMaxCheckpointBytes);
  if (!file.error.empty()) {
    if (file.error.rfind("is ", 0) == 0 || file.error.rfind("the path", 0) == 0)
      throw FileError("cannot read checkpoint '" + path + "': it " + (file.error.rfind("is ", 0) == 0 ? "" : "is refused: ") + file.error);
    throw FileError("cannot open checkpoint '" + path + "': " + file.error);
  }
  return file.text;
}

std::string checkpoint_text(const Learner& learner) {
  return seal_document(learner.type_name(), learner.checkpoint_payload());
}

std::unique_ptr<Learner> learner_from_checkpoint(const std::string& text, const std::string& origin) {
  const auto [type, payload] = open_document(text, origin);
  if (const std::string deep = json_depth_problem(payload); !deep.empty()) throw CheckpointError(origin + ": " + deep);
  try {
    if (type == "PreferenceLearner") return std::make_unique<PreferenceLearner>(PreferenceLearner::from_checkpoint_payload(payload));
    if (type == "PolicyLearner") return std::make_unique<PolicyLearner>(PolicyLearner::from_checkpoint_payload(payload));
    if (type == "StateLearner") return std::make_unique<StateLearner>(StateLearner::from_checkpoint_payload(payload));
    throw CheckpointError(origin + " holds a '" + type + "'; known types are PreferenceLearner, PolicyLearner, StateLearner");
  } catch (const json::exception& e) {
    throw CheckpointError(origin + ": the checkpoint payload is not a valid model document (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(origin + ": the checkpoint holds an invalid model (" + e.what() + ")");
  }
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  // Only a regular file is replaced (rename would replace a device node or a FIFO as well).
  if (const std::string problem = output_path_problem(path); !problem.empty())
    throw FileError("cannot write '" + path + "': it " + (problem.rfind("is ", 0) == 0 ? "" : "is refused: ") + problem);
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError("cannot write '" + temporary + "': " + std::strerror(errno));
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      throw FileError("cannot write '" + temporary + "': " + std::strerror(error));
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw FileError("cannot flush '" + temporary + "': " + std::strerror(error));
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw FileError("cannot replace '" + path + "': " + std::strerror(error));
  }
  const std::size_t slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);  // makes the rename itself durable
    ::close(dir);
  }
}

void save_model(const Learner& learner, const std::string& path) { write_file_atomically(path, checkpoint_text(learner)); }

std::unique_ptr<Learner> load_model(const std::string& path) {
  return learner_from_checkpoint(read_file(path), "'" + path + "'");
}

namespace {
template <typename Expected>
Expected load_as(const std::string& path, const char* expected) {
  std::unique_ptr<Learner> learner = load_model(path);
  if (auto* p = dynamic_cast<Expected*>(learner.get())) return std::move(*p);
  throw CheckpointError("'" + path + "' holds a " + learner->type_name() + ", not a " + expected);
}
}  // namespace

PreferenceLearner load_preference_learner(const std::string& path) {
  return load_as<PreferenceLearner>(path, "PreferenceLearner");
}

PolicyLearner load_policy_learner(const std::string& path) { return load_as<PolicyLearner>(path, "PolicyLearner"); }

}  // namespace rapidadapt
