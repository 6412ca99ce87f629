// radatlas command line: subcommands info, devices, atlas, bake, render.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "cli/cli.h"

int main(int argc, char** argv) {
  using namespace radatlas;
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
    if (e.get_exit_code() == 0) return app.exit(e);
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
