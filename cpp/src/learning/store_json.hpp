#pragma once
// Evidence stores to and from JSON, for the learners' checkpoint payloads (private to the library).
#include <nlohmann/json.hpp>

#include "rapidadapt/learning/evidence_store.hpp"

namespace rapidadapt {

// {"counts": [...], "data": [[behavior, offer], ...], "offers": n}
nlohmann::json store_to_json(const EvidenceStore& store);
// Replaces the store's contents; throws std::invalid_argument (or nlohmann::json::exception) when
// the document does not fit the store's rule and size.
void restore_store(EvidenceStore& store, const nlohmann::json& j);

}  // namespace rapidadapt
