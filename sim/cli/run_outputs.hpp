#pragma once
// The run writers live in the library (fssim/jobs/run_outputs.hpp); the CLI and the Python
// module call them under their old names.

#include "fssim/jobs/run_outputs.hpp"

namespace fssim::cli {

using fssim::writeRunAndRenders;

}  // namespace fssim::cli
