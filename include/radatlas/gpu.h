// radatlas: the GPU context (Vulkan, headless). Created once by the caller and passed down to
// every stage that uses the GPU; never global. The full type lives in src/gpu/context.h.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace radatlas::gpu {

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  std::string type;        // "discrete", "integrated", "virtual", "cpu", "other"
  uint32_t apiVersion = 0; // VK_MAKE_API_VERSION
  std::string apiString;   // "1.3.230"
  std::string driver;      // driver name/info when available
  bool suitable = false;   // has a graphics+compute queue and the features radatlas needs
  std::string unsuitableReason;  // why not, when !suitable (e.g. "no VK_KHR_push_descriptor")
};

struct ContextOptions {
  /// "" picks the best suitable device (discrete, then integrated, virtual, CPU); a number
  /// picks that index; anything else picks the first device whose name contains it
  /// (case-insensitive).
  std::string device;
  /// Enables VK_LAYER_KHRONOS_validation and counts its messages (much slower: for tests and
  /// debugging). Also enabled when the environment variable RADATLAS_VALIDATION=1 is set (the
  /// tests set it).
  bool validation = false;
  /// With validation: also called with each message (warnings and errors; `error` is true for
  /// error severity), from whichever thread the layer reports on, including during the
  /// context's destruction. The CLI prints them on stderr.
  std::function<void(bool error, const std::string& message)> validationSink;
};

class Context;

/// Lists Vulkan physical devices, in the driver's order (index = position). Creates and destroys a
/// temporary Vulkan instance. Throws Error(System) when no Vulkan loader/driver exists. Cost: about
/// as much as an instance creation (tens of ms on lavapipe).
std::vector<DeviceInfo> listDevices();

/// Index into listDevices() that createContext would pick for this selector. Throws Error(Input)
/// naming the selector when no device matches, the index is out of range, or the matching device
/// is not suitable (the reason is in the message); Error(System) when no device is suitable.
/// Cost: O(devices), no Vulkan call.
uint32_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& selector);

/// Creates instance, device, queue and command pool: the context every GPU stage takes by
/// reference. Cost: about 0.1-0.2 s on lavapipe. (shared_ptr so that callers need not see the
/// complete type.) The context must outlive every call given it. Its queue and command pool are
/// guarded by a mutex, so stages called from several threads on one context take turns at each
/// submission (buildAtlas itself uses it from a thread of its own); one context per thread avoids
/// that contention. Throws Error(System) on any Vulkan failure (naming the call), or when validation is
/// requested and the layer is missing; selector problems as chooseDevice.
std::shared_ptr<Context> createContext(const ContextOptions& options = {});

/// Name of the device a context runs on, and the number of validation messages (warnings and
/// errors) it has seen so far (0 when validation is off). Cost: none (stored values).
std::string deviceName(const Context& context);
uint64_t validationMessageCount(const Context& context);
/// The validation messages of error severity among them.
uint64_t validationErrorCount(const Context& context);

/// Size in bytes of the largest device-local memory heap (VkPhysicalDeviceMemoryProperties), and
/// whether that heap is host memory (a CPU device such as lavapipe reports
/// VK_PHYSICAL_DEVICE_TYPE_CPU: its "device" allocations are the process's own memory).
/// What a bake's memory estimate compares its device part with. Cost: one Vulkan query.
struct DeviceMemory {
  uint64_t heapBytes = 0;
  bool hostMemory = false;
};
DeviceMemory deviceMemory(const Context& context);

}  // namespace radatlas::gpu
