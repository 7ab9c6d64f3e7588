#include "learning/rule_json.hpp"

#include <stdexcept>
#include <string>

namespace rapidadapt {

using nlohmann::json;

void check_keys(const json& j, std::initializer_list<const char*> allowed, const std::string& where) {
  if (!j.is_object()) throw std::invalid_argument(where + " must be a JSON object");
  for (const auto& item : j.items()) {
    bool known = false;
    std::string list;
    for (const char* key : allowed) {
      known = known || item.key() == key;
      list += std::string(list.empty() ? "" : ", ") + key;
    }
    if (!known) throw std::invalid_argument(where + ": unknown field '" + item.key() + "'; allowed: " + list);
  }
}

json rule_to_json(const KeepingRule& rule) {
  json j = {{"estimator", to_string(estimator_of(rule))}};
  if (const auto* s = std::get_if<SignificanceConfig>(&rule)) {
    j.update({{"kind", "significance"}, {"theta", s->theta}, {"u", s->u}, {"criterion", to_string(s->criterion)},
              {"liveness", s->liveness}, {"forget", to_string(s->forget)}, {"capacity", s->capacity}});
  }
  if (std::holds_alternative<KeepAll>(rule)) j["kind"] = "keep_all";
  if (const auto* w = std::get_if<Window>(&rule)) j.update({{"kind", "window"}, {"n", w->n}});
  if (const auto* f = std::get_if<Forgetting>(&rule)) j.update({{"kind", "forgetting"}, {"decay", f->decay}});
  return j;
}

KeepingRule rule_from_json(const json& j) {
  const std::string kind = j.value("kind", std::string("significance"));
  const Estimator estimator = parse_estimator(j.value("estimator", std::string("mean")));
  KeepingRule rule;
  if (kind == "significance") {
    check_keys(j, {"kind", "theta", "u", "criterion", "liveness", "forget", "capacity", "estimator"}, "rule");
    const SignificanceConfig d;
    rule = SignificanceConfig{j.value("theta", d.theta), j.value("u", d.u),
                              parse_criterion(j.value("criterion", to_string(d.criterion))), j.value("liveness", d.liveness),
                              parse_forget(j.value("forget", to_string(d.forget))), j.value("capacity", d.capacity),
                              estimator};
  } else if (kind == "keep_all") {
    check_keys(j, {"kind", "estimator"}, "rule");
    rule = KeepAll{estimator};
  } else if (kind == "window") {
    check_keys(j, {"kind", "n", "estimator"}, "rule");
    rule = Window{j.at("n").get<int>(), estimator};
  } else if (kind == "forgetting") {
    check_keys(j, {"kind", "decay", "estimator"}, "rule");
    rule = Forgetting{j.at("decay").get<double>(), estimator};
  } else {
    throw std::invalid_argument("rule kind '" + kind + "' is unknown: allowed are significance, keep_all, window, forgetting");
  }
  validate(rule);
  return rule;
}

}  // namespace rapidadapt
