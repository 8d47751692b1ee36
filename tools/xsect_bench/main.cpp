// xsect_bench: times xsect::core::reconstruct on inputs and prints one Markdown table row
// each (docs/core-performance.md): the paper's Table-1 columns, the CPU seconds per stage,
// the total wall and CPU seconds and the peak memory. Inputs: section files (.json, .csl,
// .contour) or phantom specs "phantom:FAMILY[:COUNT[:SEGMENTS]]" (xsect/eval/sphere_phantom.h).
// Every input runs in its own child process, so CPU time and peak memory are its own.
// CPU seconds are the honest number on a shared machine (wall time grows with the load).
// Usage: xsect_bench [--threads N] [--validate] INPUT...
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/eval/validate_output.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace {

std::vector<std::string> split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::size_t a = 0;
  for (std::size_t b; (b = s.find(c, a)) != std::string::npos; a = b + 1) out.push_back(s.substr(a, b - a));
  out.push_back(s.substr(a));
  return out;
}

xsect::sections::SectionSet load(const std::string& spec) {
  if (spec.rfind("phantom:", 0) == 0) {
    const auto f = split(spec, ':');
    xsect::eval::SpherePhantomOptions po;
    const auto fam = xsect::eval::parse_plane_family(f.size() > 1 ? f[1] : "");
    if (!fam) throw xsect::InputError(spec, std::nullopt, "family", "unknown plane family");
    po.planes = *fam;
    if (f.size() > 2) po.count = std::stoi(f[2]);
    if (f.size() > 3) po.segments = std::stoi(f[3]);
    auto s = xsect::eval::make_sphere_phantom_sections(xsect::eval::default_sphere_phantom(), po);
    xsect::sections::validate_sections(s, spec);
    return s;
  }
  xsect::sections::ReadNotes notes;
  auto s = xsect::sections::read_sections_any(spec, &notes);
  xsect::sections::validate_sections(s, spec, &notes);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  xsect::core::ReconstructOptions opt;
  bool validate = false;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) opt.threads = std::atoi(argv[++i]);
    else if (a == "--validate") validate = true;
    else inputs.push_back(a);
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "usage: xsect_bench [--threads N] [--validate] INPUT...\n");
    return 2;
  }
  std::printf("| input | sections | input vertices | pieces | diagram cells | label cells | overlays | "
              "out vertices | out triangles | pieces CPU s | diagram CPU s | labels CPU s | interfaces CPU s | "
              "conform CPU s | total s | CPU s | peak MB | issues |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& in : inputs) {
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) {
      std::perror("fork");
      return 1;
    }
    if (pid > 0) {
      int status = 0;
      waitpid(pid, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        std::printf("| %s | crashed (status %d) |\n", in.c_str(), status);
      continue;
    }
    try {
      const auto s = load(in);
      const auto r = xsect::core::reconstruct(s, opt);
      const auto& st = r.stats;
      auto stage = [&](const char* n) {
        for (const auto& g : st.stages)
          if (g.name == n) return g.cpu_seconds;
        return 0.0;
      };
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      const double cpu = double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                         1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
      std::string issues = "-";
      if (validate) {
        const auto v = xsect::eval::validate_interface_mesh(r.interfaces, &s);
        issues = std::to_string(v.issues.size() + st.rounding_defects.size());
      }
      std::printf("| %s | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %zu | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.0f | %s |\n",
                  in.c_str(), st.sections, st.input_vertices, st.pieces, st.diagram_cells, st.label_cells,
                  st.overlays, st.output_vertices, st.output_triangles, stage("pieces"), stage("diagram"),
                  stage("labels"), stage("interfaces"), stage("conform"), st.seconds_total, cpu,
                  double(ru.ru_maxrss) / 1024.0, issues.c_str());
    } catch (const std::exception& e) {
      std::printf("| %s | error: %s |\n", in.c_str(), e.what());
    }
    std::fflush(stdout);
    _exit(0);
  }
  return 0;
}
