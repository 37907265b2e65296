#pragma once
// The YAML front of the loader harnesses: the fuzzer's bytes as YAML text, or nothing when
// YAML::Load itself refuses them (a syntax error, which the file loaders turn into InputError).
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace fssim::fuzz {

inline std::optional<YAML::Node> loadYaml(const uint8_t* data, std::size_t size) {
  try {
    return YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

}  // namespace fssim::fuzz
