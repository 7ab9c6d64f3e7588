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

std::string describe_json(const json& v) {
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + " items";
  if (v.is_object()) return "an object with " + std::to_string(v.size()) + " fields";
  std::string text = v.is_string() ? json(v.get_ref<const std::string&>().substr(0, 40)).dump() : v.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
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
  if (!j.is_object()) throw std::invalid_argument("rule must be a JSON object");
  const std::string kind = strict_field<std::string>(j, "kind", "significance", "rule");
  const Estimator estimator = parse_estimator(strict_field<std::string>(j, "estimator", "mean", "rule"));
  KeepingRule rule;
  if (kind == "significance") {
    check_keys(j, {"kind", "theta", "u", "criterion", "liveness", "forget", "capacity", "estimator"}, "rule");
    const SignificanceConfig d;
    rule = SignificanceConfig{strict_field(j, "theta", d.theta, "rule"), strict_field(j, "u", d.u, "rule"),
                              parse_criterion(strict_field(j, "criterion", std::string(to_string(d.criterion)), "rule")),
                              strict_field(j, "liveness", d.liveness, "rule"),
                              parse_forget(strict_field(j, "forget", std::string(to_string(d.forget)), "rule")),
                              strict_field(j, "capacity", d.capacity, "rule"), estimator};
  } else if (kind == "keep_all") {
    check_keys(j, {"kind", "estimator"}, "rule");
    rule = KeepAll{estimator};
  } else if (kind == "window") {
    check_keys(j, {"kind", "n", "estimator"}, "rule");
    if (!j.contains("n")) throw std::invalid_argument("rule kind 'window' needs the field 'n' (the number of data kept)");
    rule = Window{strict_value<int>(j.at("n"), "rule.n"), estimator};
  } else if (kind == "forgetting") {
    check_keys(j, {"kind", "decay", "estimator"}, "rule");
    if (!j.contains("decay")) throw std::invalid_argument("rule kind 'forgetting' needs the field 'decay'");
    rule = Forgetting{strict_value<double>(j.at("decay"), "rule.decay"), estimator};
  } else {
    throw std::invalid_argument("rule kind '" + kind + "' is unknown: allowed are significance, keep_all, window, forgetting");
  }
  validate(rule);
  return rule;
}

}  // namespace rapidadapt
