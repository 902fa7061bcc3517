/// @file safetensors.h
/// @brief Reading weight files in the safetensors format (huggingface/safetensors): an
/// 8-byte little-endian header length, a JSON header naming each tensor's dtype, shape and
/// byte range, then the raw little-endian data. No code runs on load (unlike a pickle), so
/// a C++ node can load the trained policy without torch. Only float32 ("F32") tensors are
/// read (rl2 writes nothing else); a free-form "__metadata__" object of strings is returned.
#pragma once

#include <map>
#include <string>

#include "rl2/policy_network.h"

namespace rl2 {

struct SafetensorsFile {
  WeightMap tensors;                            ///< by name
  std::map<std::string, std::string> metadata;  ///< the "__metadata__" entries
};

/// Reads `path`; throws std::runtime_error naming the file and what is wrong with it
/// (missing, truncated, bad header, a tensor that is not F32 or whose bytes do not fit).
SafetensorsFile readSafetensors(const std::string& path);

/// The same from bytes already in memory (`what` names them in errors).
SafetensorsFile parseSafetensors(const std::string& bytes, const std::string& what);

}  // namespace rl2
