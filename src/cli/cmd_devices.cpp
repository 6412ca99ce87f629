// `radatlas devices`: the Vulkan devices, their type and API version, and the one chosen.
#include <cstdio>

#include "cli/cli.h"

namespace radatlas::cli {

void registerDevices(CLI::App& app, Globals& g) {
  CLI::App* cmd = app.add_subcommand("devices", "List Vulkan devices and the one radatlas would use");
  cmd->callback([&g] {
    std::vector<gpu::DeviceInfo> devices = gpu::listDevices();
    int chosen = -1;
    std::string why;
    Error::Kind kind = Error::System;
    try {
      chosen = int(gpu::chooseDevice(devices, g.device));
    } catch (const Error& e) {
      why = e.what();
      kind = e.kind();  // a --device that names no device is the user's (2), none usable the machine's (3)
    }
    if (g.json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& d : devices)
        j.push_back({{"index", d.index}, {"name", d.name}, {"type", d.type}, {"api", d.apiString},
                     {"driver", d.driver}, {"suitable", d.suitable}, {"chosen", int(d.index) == chosen}});
      std::printf("%s\n", nlohmann::json{{"devices", j}, {"chosen", chosen}}.dump(2).c_str());
    } else if (!g.quiet) {
      std::printf("%-5s %-10s %-9s %-8s %s\n", "index", "type", "api", "chosen", "name");
      for (const auto& d : devices)
        std::printf("%-5u %-10s %-9s %-8s %s%s\n", d.index, d.type.c_str(), d.apiString.c_str(),
                    int(d.index) == chosen ? "*" : "", d.name.c_str(), d.suitable ? "" : " (unsuitable)");
    }
    if (chosen < 0) throw Error(why, kind);
  });
}

}  // namespace radatlas::cli
