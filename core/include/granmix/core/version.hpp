#pragma once
// Build provenance: recorded in every result granmix writes.
namespace granmix {
const char* version();       // project version, e.g. "0.1.0"
const char* git_revision();  // git commit of the source tree ("-dirty" if modified)
}  // namespace granmix
