#include "rapidadapt/loop/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <boost/crc.hpp>
#include <nlohmann/json.hpp>

#include "learning/rule_json.hpp"

namespace rapidadapt {
namespace {

using nlohmann::json;

const char* const kMagic = "rapidadapt-model";

std::uint32_t crc32(const std::string& bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

json store_json(const EvidenceStore& store) {
  json data = json::array();
  for (const Datum& d : store.data()) data.push_back({d.behavior, d.offer});
  return {{"counts", std::vector<double>(store.counts().data(), store.counts().data() + store.counts().size())},
          {"data", data},
          {"offers", store.offers()}};
}

void restore_store(EvidenceStore& store, const json& j) {
  std::vector<Datum> data;
  for (const json& d : j.at("data")) data.push_back(Datum{d.at(0).get<int>(), d.at(1).get<std::int64_t>()});
  const std::vector<double> counts = j.at("counts").get<std::vector<double>>();
  store.restore(std::move(data), Eigen::Map<const Eigen::VectorXd>(counts.data(), static_cast<Eigen::Index>(counts.size())),
                j.at("offers").get<std::int64_t>());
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError("cannot open checkpoint '" + path + "': " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string checkpoint_text(const PreferenceLearner& learner) {
  const json payload = {{"behaviors", learner.behaviors()}, {"rule", rule_to_json(learner.store().rule())},
                        {"store", store_json(learner.store())}};
  return seal_document("PreferenceLearner", payload.dump());
}

std::string checkpoint_text(const PolicyLearner& learner) {
  json stores = json::array();
  for (int i = 0; i < learner.sensors(); ++i) {
    for (int d = 0; d < learner.sensor_states()[static_cast<std::size_t>(i)]; ++d) stores.push_back(store_json(learner.store(i, d)));
  }
  const json payload = {{"behaviors", learner.behaviors()},       {"sensor_states", learner.sensor_states()},
                        {"rule", rule_to_json(learner.rule())},        {"prior_store", store_json(learner.prior_store())},
                        {"stores", stores}};
  return seal_document("PolicyLearner", payload.dump());
}

Learner learner_from_checkpoint(const std::string& text, const std::string& origin) {
  const auto [type, payload] = open_document(text, origin);
  try {
    const json j = json::parse(payload);
    const int m = j.at("behaviors").get<int>();
    const KeepingRule rule = rule_from_json(j.at("rule"));
    if (type == "PreferenceLearner") {
      PreferenceLearner learner(m, rule);
      restore_store(learner.mutable_store(), j.at("store"));
      learner.refresh();
      return learner;
    }
    if (type == "PolicyLearner") {
      PolicyLearner learner(m, j.at("sensor_states").get<std::vector<int>>(), rule);
      restore_store(learner.mutable_prior_store(), j.at("prior_store"));
      const json& stores = j.at("stores");
      std::size_t k = 0;
      for (int i = 0; i < learner.sensors(); ++i) {
        for (int d = 0; d < learner.sensor_states()[static_cast<std::size_t>(i)]; ++d) {
          if (k >= stores.size()) throw CheckpointError(origin + " holds fewer proposition stores than its sensors need");
          restore_store(learner.mutable_store(i, d), stores.at(k++));
        }
      }
      if (k != stores.size()) throw CheckpointError(origin + " holds more proposition stores than its sensors need");
      learner.refresh();
      return learner;
    }
    throw CheckpointError(origin + " holds a '" + type + "'; known types are PreferenceLearner, PolicyLearner");
  } catch (const json::exception& e) {
    throw CheckpointError(origin + ": the checkpoint payload is not a valid model document (" + e.what() + ")");
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(origin + ": the checkpoint holds an invalid model (" + e.what() + ")");
  }
}

void write_file_atomically(const std::string& path, const std::string& contents) {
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

void save_model(const PreferenceLearner& learner, const std::string& path) {
  write_file_atomically(path, checkpoint_text(learner));
}

void save_model(const PolicyLearner& learner, const std::string& path) {
  write_file_atomically(path, checkpoint_text(learner));
}

Learner load_model(const std::string& path) { return learner_from_checkpoint(read_file(path), "'" + path + "'"); }

PreferenceLearner load_preference_learner(const std::string& path) {
  Learner learner = load_model(path);
  if (auto* p = std::get_if<PreferenceLearner>(&learner)) return std::move(*p);
  throw CheckpointError("'" + path + "' holds a PolicyLearner, not a PreferenceLearner");
}

PolicyLearner load_policy_learner(const std::string& path) {
  Learner learner = load_model(path);
  if (auto* p = std::get_if<PolicyLearner>(&learner)) return std::move(*p);
  throw CheckpointError("'" + path + "' holds a PreferenceLearner, not a PolicyLearner");
}

}  // namespace rapidadapt
