#pragma once
// The inverse of node_name for the stage readers (src/io/ only, next to nlohmann-json):
// "P12" -> 12, "chassis" -> kChassisNode; anything else throws std::invalid_argument.
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "mechfab/observations.hpp"

namespace mechfab::io {

inline NodeId node_of(const nlohmann::json& j) {
  const std::string n = j.get<std::string>();
  if (n == "chassis") return kChassisNode;
  if (n.size() < 2 || n[0] != 'P') throw std::invalid_argument("not a part name: " + n);
  std::size_t used = 0;
  const NodeId id = std::stoll(n.substr(1), &used);
  if (used != n.size() - 1) throw std::invalid_argument("not a part name: " + n);
  return id;
}

}  // namespace mechfab::io
