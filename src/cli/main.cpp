// radatlas command line: subcommands info, devices, atlas, bake, render.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <csignal>
#include <unistd.h>

#include "cli/cli.h"
#include "core/file.h"

namespace {

// SIGINT / SIGTERM: remove the temporaries being written (a half-written file, a bake
// directory not yet swapped in), so that what is left is the old output or the new one, never
// a mix; then exit 128 + signal as shells do (130, 143).
void onTerminate(int sig) {
  radatlas::removeTemporariesNow();
  ::_exit(128 + sig);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace radatlas;
  struct sigaction sa = {};
  sa.sa_handler = onTerminate;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Past a file size limit (ulimit -f), write() fails with EFBIG instead of the process being
  // killed: the error path names the file, exits 3 and removes the temporaries.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"radatlas: bakes radiosity into lightmap texture atlases (Vulkan, headless)", "radatlas"};
  app.set_version_flag("--version", std::string("radatlas ") + version());
  cli::Globals g;
  app.add_flag("--quiet,-q", g.quiet, "No progress or tables; errors only")->trigger_on_parse();
  app.add_flag("--json", g.json, "Machine-readable JSON on stdout")->trigger_on_parse();
  app.add_flag("--validation", g.validation, "Enable Vulkan validation layers");
  app.add_option("--device", g.device, "GPU: index or name substring (see `radatlas devices`)");
  app.require_subcommand(1);
  app.fallthrough();
  cli::registerInfo(app, g);
  cli::registerDevices(app, g);
  cli::registerAtlas(app, g);
  cli::registerBake(app, g);
  cli::registerRender(app, g);
  try {
    app.parse(argc, argv);
    // Every context is gone by now, so messages from their teardown are counted too.
    if (const uint64_t errors = cli::validationErrorsReported()) {
      std::fprintf(stderr, "radatlas: %llu Vulkan validation error%s reported (printed above)\n",
                   (unsigned long long)errors, errors == 1 ? "" : "s");
      return 3;
    }
    if (!g.validation) {
      // Done: every output file is closed and renamed, the GPU context is destroyed. Skipping the
      // static destructors and library unloading that remain (the Vulkan driver's LLVM on
      // lavapipe) saves several milliseconds of a short command. With --validation the normal
      // exit stays, so that the layers see the whole teardown.
      std::fflush(nullptr);
      std::_Exit(0);
    }
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" that exit 0; bad options exit 2 with one line.
    // --json --version: the version as JSON too, so that a script reads every stdout the same way.
    if (e.get_exit_code() == 0 && g.json && dynamic_cast<const CLI::CallForVersion*>(&e)) {
      std::printf("{\"version\": \"%s\"}\n", version());
      return 0;
    }
    if (e.get_exit_code() == 0) return app.exit(e);
    // "radatlas foo": CLI11 says only that a subcommand is required; say which word it took.
    if (app.get_subcommands().empty() && !app.remaining().empty() && app.remaining().front().rfind('-', 0) != 0) {
      std::fprintf(stderr, "radatlas: unknown subcommand '%s' (info, devices, atlas, bake, render; see radatlas --help)\n",
                   app.remaining().front().c_str());
      return 2;
    }
    std::fprintf(stderr, "radatlas: %s (see radatlas --help)\n", e.what());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "radatlas: %s\n", cli::flagMessage(e.what()).c_str());
    return cli::exitStatus(e);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "radatlas: out of memory\n");
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "radatlas: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
