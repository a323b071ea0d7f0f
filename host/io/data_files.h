#pragma once
// Files brickcast ships beside its binary (the Slurm job script, the plot scripts), found from
// the executable's own place rather than a compiled-in source path, so a binary that is
// installed (cmake --install) or moved with its share/ folder keeps finding them:
//   $BRICKCAST_DATA_DIR, if set;
//   EXE_DIR/../share/brickcast (installed: PREFIX/bin/brickcast, PREFIX/share/brickcast);
//   EXE_DIR/share/brickcast (the build tree: build/brickcast, build/share/brickcast).
#include <filesystem>
#include <string>

namespace bc {

// The running process's executable (/proc/self/exe).
std::filesystem::path this_executable();

// `relative` (e.g. "slurm/brickcast-agent.sbatch") in the data folder of the brickcast binary
// `exe`; throws bc::Error naming every place looked in when it is in none.
std::filesystem::path data_file(const std::string& relative, const std::filesystem::path& exe = this_executable());

}  // namespace bc
