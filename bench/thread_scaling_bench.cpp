// How the smurf tool's commands scale from one thread to two (issue #20): render, lineart and
// curvature on the project's datasets, each run as the user runs it (a process of the `smurf`
// tool next to this program, with -j 1 and -j 2, alternating, three rounds, the best of each),
// its output compared byte for byte between the thread counts and between the rounds. Beside
// the whole process's wall time, the command's own phases (its --timing line: making the
// surface, the parallel work, writing the output), each with its speed-up.
//
//   thread_scaling_bench [data-dir]   (default ../shared/data)
//
// Threads: -j N caps every parallel loop of the command at N (smurf::setMaxThreads, which also
// caps Embree's and oneTBB's own). The work is split into many more pieces than threads, taken
// as threads become free: pictures in 16 x 16 pixel tiles, line-art hatching seed by seed,
// mesh curvature in runs of 1024 vertices; so the same code uses more cores where there are.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The phases of a --timing line "seconds: surface 0.1, render 0.2, output 0.3", in order.
std::vector<std::pair<std::string, double>> phases(const std::string& err) {
  std::vector<std::pair<std::string, double>> out;
  const std::size_t at = err.rfind("seconds: ");
  if (at == std::string::npos) return out;
  std::istringstream line(err.substr(at + 9, err.find('\n', at) - at - 9));
  for (std::string item; std::getline(line, item, ',');) {
    std::istringstream words(item);
    std::string name;
    double value = 0.0;
    if (words >> name >> value) out.emplace_back(name, value);
  }
  return out;
}

struct Run {
  double wall = 0.0;
  std::vector<std::pair<std::string, double>> phases;
  std::string output;
  bool ok = false;
};

// One process: the tool with `args`, -j threads, its output to `out`.
Run runTool(const fs::path& tool, const std::vector<std::string>& args, int threads, const fs::path& out,
            const fs::path& err) {
  std::vector<std::string> argv = {tool.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const std::string& a : {std::string("-j"), std::to_string(threads), std::string("--timing"), std::string("-o"),
                               out.string()}) {
    argv.push_back(a);
  }
  std::vector<char*> cargs;
  for (std::string& a : argv) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  Run r;
  std::fflush(stdout);  // the child must not write this program's buffered lines again
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    execv(cargs[0], cargs.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return r;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  const std::string e = slurp(err);
  if (!r.ok) std::fprintf(stderr, "thread_scaling_bench: %s failed:\n%s\n", argv[1].c_str(), e.c_str());
  r.phases = phases(e);
  r.output = slurp(out);
  return r;
}

struct Case {
  std::string name;
  std::vector<std::string> args;
  std::string extension;
};

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = argc > 1 ? argv[1] : "../shared/data";
  const fs::path tool = fs::canonical("/proc/self/exe").parent_path() / "smurf";
  if (!fs::exists(tool)) {
    std::fprintf(stderr, "thread_scaling_bench: the smurf tool is not at %s\n", tool.c_str());
    return 1;
  }
  const std::string meshes = (data / "meshes").string() + "/", volumes = (data / "volumes").string() + "/";
  const std::vector<std::string> ct = {"--volume", volumes + "cthead_256x256x113_uint16be.raw", "--raw",
                                       "256x256x113:uint16:big:1,1,2", "--iso", "1150", "--kernel", "bspline",
                                       "--view", "0,1,0", "--up", "0,0,-1"};
  auto join = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  // The file each command reads: its first argument after the command's name, or that first
  // option's value (--mesh, --volume); a case whose file is missing is left out.
  const std::vector<Case> cases = {
      {"render lucy, shaded 1024^2", {"render", "--mesh", meshes + "lucy.ply", "--size", "1024x1024", "--no-progress"},
       ".png"},
      {"render lucy, transparent 1024^2",
       {"render", "--mesh", meshes + "lucy.ply", "--size", "1024x1024", "--mode", "transparent", "--no-progress"}, ".png"},
      {"render CT head, curvature 1024^2",
       join(join({"render"}, ct), {"--mode", "curvature", "--size", "1024x1024", "--no-progress"}), ".png"},
      {"lineart lucy (paper's rule)", {"lineart", meshes + "lucy.ply", "--no-progress"}, ".svg"},
      {"lineart bunny --tone", {"lineart", meshes + "bunny.ply", "--tone", "--no-progress"}, ".svg"},
      {"lineart CT head --tone", join(join({"lineart"}, ct), {"--tone", "--no-progress"}), ".svg"},
      {"curvature lucy (jet)", {"curvature", meshes + "lucy.ply"}, ".csv"},
      {"curvature horse (jet)", {"curvature", meshes + "horse.ply"}, ".csv"},
  };
  const fs::path tmp = fs::temp_directory_path() / ("smurf_thread_scaling_" + std::to_string(getpid()));
  fs::create_directories(tmp);
  std::printf("smurf tool commands on 1 and 2 threads (-j), best of 3 alternating rounds; seconds\n");
  std::printf("%-34s %9s %9s %8s  %s\n", "command", "1 thread", "2 threads", "speed-up", "output");
  for (const Case& c : cases) {
    if (!fs::exists(c.args[1].rfind("--", 0) == 0 ? c.args[2] : c.args[1])) {
      std::printf("%-34s (data not found)\n", c.name.c_str());
      continue;
    }
    std::array<Run, 2> best;
    std::string first;  // the first run's output, which every other run must repeat
    bool same = true, ok = true;
    for (int round = 0; round < 3; ++round) {
      for (int t = 0; t < 2; ++t) {
        const Run r = runTool(tool, c.args, t + 1, tmp / ("out" + c.extension), tmp / "err.txt");
        ok = ok && r.ok;
        if (round == 0 && t == 0) first = r.output;
        same = same && r.output == first;
        if (round == 0 || r.wall < best[t].wall) best[t].wall = r.wall;
        if (round == 0) best[t].phases = r.phases;
        for (std::size_t k = 0; k < r.phases.size() && k < best[t].phases.size(); ++k) {
          best[t].phases[k].second = std::min(best[t].phases[k].second, r.phases[k].second);
        }
      }
    }
    if (!ok) {
      std::printf("%-34s (failed)\n", c.name.c_str());
      continue;
    }
    std::printf("%-34s %9.3f %9.3f %8.2f  %s\n", c.name.c_str(), best[0].wall, best[1].wall, best[0].wall / best[1].wall,
                same ? "identical" : "DIFFERS between runs or thread counts");
    std::string line = "    ";
    for (std::size_t k = 0; k < best[0].phases.size() && k < best[1].phases.size(); ++k) {
      char part[128];
      std::snprintf(part, sizeof part, "%s%s %.3f / %.3f (%.2f)", k ? "; " : "", best[0].phases[k].first.c_str(),
                    best[0].phases[k].second, best[1].phases[k].second,
                    best[0].phases[k].second / std::max(best[1].phases[k].second, 1e-9));
      line += part;
    }
    std::printf("%s\n", line.c_str());
  }
  fs::remove_all(tmp);
  return 0;
}
