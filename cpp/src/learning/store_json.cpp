#include "learning/store_json.hpp"

#include <vector>

namespace rapidadapt {

using nlohmann::json;

json store_to_json(const EvidenceStore& store) {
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

}  // namespace rapidadapt
