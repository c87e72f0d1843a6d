#include "kdem/run_checkpoint.hpp"

#include <filesystem>

#include "kdem/engine_checkpoint.hpp"
#include "kdem/h5_output.hpp"
#include "kdem/version.hpp"

namespace kdem {

std::string run_checkpoint_path(const std::string& out_dir) {
  return (std::filesystem::path(out_dir) / ".kdem.checkpoint.h5").string();
}

void write_run_checkpoint(const std::string& path, const RunCheckpoint& k) {
  const std::string partial = path + ".partial";
  {
    H5Output h5(partial);
    h5.write_text("/config", k.config);
    h5.set_attribute("/", "kdem_version", std::string(kVersion));
    h5.set_attribute("/", "git_hash", std::string(kGitHash));
    h5.set_attribute("/", "next_toggle", k.next_toggle);
    h5.set_attribute("/", "thermo_bytes", k.thermo_bytes);
    h5.set_attribute("/", "wall_seconds", k.wall_seconds);
    write_engine_state(h5, "/engine", k.engine);
    h5.flush();
  }
  std::filesystem::rename(partial, path);
}

RunCheckpoint read_run_checkpoint(const std::string& path) {
  const H5Output h5(path, H5Mode::read);
  RunCheckpoint k;
  k.config = h5.read_text("/config");
  k.next_toggle = h5.attribute_long("/", "next_toggle");
  k.thermo_bytes = h5.attribute_long("/", "thermo_bytes");
  k.wall_seconds = h5.attribute_double("/", "wall_seconds");
  k.engine = read_engine_state(h5, "/engine");
  if (k.next_toggle < 0 || k.thermo_bytes < 0 || k.engine.step < 0)
    throw std::runtime_error(path + ": negative step, toggle or thermo offset in the checkpoint");
  return k;
}

}  // namespace kdem
