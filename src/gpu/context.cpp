// Vulkan instance, device selection and the Context: headless (no surface extensions), one
// graphics+compute queue, a command pool and a fence for synchronous submissions.
#include "gpu/context.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>

namespace radatlas::gpu {

void onValidationMessage(Context* ctx, bool error, const char* message);

namespace {

const char* resultName(VkResult r) {
  switch (r) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
    case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
    case VK_ERROR_TOO_MANY_OBJECTS: return "VK_ERROR_TOO_MANY_OBJECTS";
    case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
    case VK_ERROR_FRAGMENTED_POOL: return "VK_ERROR_FRAGMENTED_POOL";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
    default: return "VkResult";
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

bool envValidation() {
  const char* v = std::getenv("RADATLAS_VALIDATION");
  return v && std::string(v) == "1";
}

bool hasExtension(const std::vector<VkExtensionProperties>& exts, const char* name) {
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

std::vector<VkExtensionProperties> deviceExtensions(VkPhysicalDevice pd) {
  uint32_t n = 0;
  check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr), "vkEnumerateDeviceExtensionProperties");
  std::vector<VkExtensionProperties> v(n);
  check(vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, v.data()), "vkEnumerateDeviceExtensionProperties");
  v.resize(n);
  return v;
}

// The queue family radatlas uses: graphics and compute in one (the spec guarantees a graphics
// family that also has compute when either exists). UINT32_MAX when there is none.
uint32_t pickQueueFamily(VkPhysicalDevice pd) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> q(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, q.data());
  uint32_t best = UINT32_MAX;
  for (uint32_t i = 0; i < n; ++i) {
    const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if ((q[i].queueFlags & need) != need) continue;
    if (best == UINT32_MAX || (q[i].timestampValidBits > 0 && q[best].timestampValidBits == 0)) best = i;
  }
  return best;
}

// Everything we query about a physical device before deciding to use it.
struct Probe {
  VkPhysicalDeviceProperties props{};
  uint32_t api = 0;  // min(device, 1.3)
  std::vector<VkExtensionProperties> exts;
  uint32_t family = UINT32_MAX;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceDynamicRenderingFeaturesKHR dyn{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES_KHR};
  VkPhysicalDeviceSynchronization2FeaturesKHR sync2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SYNCHRONIZATION_2_FEATURES_KHR};
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  bool hasAtomicFloat = false, hasDynExt = false, hasSync2Ext = false, hasPush = false, hasConservative = false;
  bool dynamicRendering = false, synchronization2 = false;
  std::string driver;
  VkDriverId driverId = VkDriverId(0);
  std::string reason;  // empty when suitable

  void query(VkPhysicalDevice pd) {
    vkGetPhysicalDeviceProperties(pd, &props);
    api = std::min(props.apiVersion, uint32_t(VK_API_VERSION_1_3));
    api = VK_MAKE_API_VERSION(0, VK_API_VERSION_MAJOR(api), VK_API_VERSION_MINOR(api), 0);
    if (api < VK_API_VERSION_1_2) {
      reason = "Vulkan " + versionString(props.apiVersion) + " < 1.2";
      return;
    }
    exts = deviceExtensions(pd);
    family = pickQueueFamily(pd);
    hasPush = hasExtension(exts, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
    hasAtomicFloat = hasExtension(exts, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
    hasDynExt = hasExtension(exts, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME);
    hasSync2Ext = hasExtension(exts, VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME);
    hasConservative = hasExtension(exts, VK_EXT_CONSERVATIVE_RASTERIZATION_EXTENSION_NAME);

    VkPhysicalDeviceDriverProperties drv{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &drv};
    vkGetPhysicalDeviceProperties2(pd, &p2);
    driver = std::string(drv.driverName);
    driverId = drv.driverID;
    if (drv.driverInfo[0]) driver += std::string(" (") + drv.driverInfo + ")";

    f2.pNext = &f11;
    f11.pNext = &f12;
    void** tail = &f12.pNext;
    if (api >= VK_API_VERSION_1_3) {
      *tail = &f13;
      tail = &f13.pNext;
    } else {
      if (hasDynExt) { *tail = &dyn; tail = &dyn.pNext; }
      if (hasSync2Ext) { *tail = &sync2; tail = &sync2.pNext; }
    }
    if (hasAtomicFloat) { *tail = &atomicFloat; tail = &atomicFloat.pNext; }
    *tail = nullptr;
    vkGetPhysicalDeviceFeatures2(pd, &f2);
    dynamicRendering = api >= VK_API_VERSION_1_3 ? f13.dynamicRendering : (hasDynExt && dyn.dynamicRendering);
    synchronization2 = api >= VK_API_VERSION_1_3 ? f13.synchronization2 : (hasSync2Ext && sync2.synchronization2);

    if (family == UINT32_MAX) reason = "no queue family with graphics and compute";
    else if (!hasPush) reason = "no VK_KHR_push_descriptor";
    else if (!dynamicRendering) reason = "no dynamic rendering";
    else if (!synchronization2) reason = "no synchronization2";
    else if (!f2.features.geometryShader) reason = "no geometry shaders";
    else if (!f2.features.fragmentStoresAndAtomics) reason = "no fragment stores and atomics";
  }
};

std::string typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

int typeRank(const std::string& t) {
  if (t == "discrete") return 0;
  if (t == "integrated") return 1;
  if (t == "virtual") return 2;
  if (t == "cpu") return 3;
  return 4;
}

VkInstance createInstance(bool validation, const VkDebugUtilsMessengerCreateInfoEXT* messenger) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "radatlas";
  app.pEngineName = "radatlas";
  app.apiVersion = VK_API_VERSION_1_3;  // the loader accepts any version from 1.1 on
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
  if (validation) {
    uint32_t n = 0;
    check(vkEnumerateInstanceLayerProperties(&n, nullptr), "vkEnumerateInstanceLayerProperties");
    std::vector<VkLayerProperties> layers(n);
    check(vkEnumerateInstanceLayerProperties(&n, layers.data()), "vkEnumerateInstanceLayerProperties");
    bool found = false;
    for (uint32_t i = 0; i < n; ++i) found |= std::strcmp(layers[i].layerName, layer) == 0;
    if (!found)
      throw Error("Vulkan validation was requested but VK_LAYER_KHRONOS_validation is not installed "
                  "(Debian package vulkan-validationlayers)", Error::System);
    ci.enabledLayerCount = 1;
    ci.ppEnabledLayerNames = &layer;
    ci.enabledExtensionCount = 1;
    ci.ppEnabledExtensionNames = &ext;
    ci.pNext = messenger;  // catches messages from vkCreateInstance / vkDestroyInstance too
  }
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw Error(std::string("vkCreateInstance failed (") + resultName(r) +
                "): no Vulkan driver found (install mesa-vulkan-drivers for lavapipe)", Error::System);
  check(r, "vkCreateInstance");
  return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t n = 0;
  check(vkEnumeratePhysicalDevices(instance, &n, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> v(n);
  if (n) check(vkEnumeratePhysicalDevices(instance, &n, v.data()), "vkEnumeratePhysicalDevices");
  v.resize(n);
  return v;
}

DeviceInfo describe(uint32_t index, VkPhysicalDevice pd, Probe& probe) {
  probe.query(pd);
  DeviceInfo d;
  d.index = index;
  d.name = probe.props.deviceName;
  d.type = typeName(probe.props.deviceType);
  d.apiVersion = probe.props.apiVersion;
  d.apiString = versionString(probe.props.apiVersion);
  d.driver = probe.driver;
  d.suitable = probe.reason.empty();
  d.unsuitableReason = probe.reason;
  return d;
}

std::vector<DeviceInfo> describeAll(VkInstance instance, const std::vector<VkPhysicalDevice>& pds) {
  std::vector<DeviceInfo> out;
  for (uint32_t i = 0; i < pds.size(); ++i) {
    Probe p;
    out.push_back(describe(i, pds[i], p));
  }
  return out;
}

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT))
    onValidationMessage(static_cast<Context*>(user), (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0,
                        data && data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;
}

}  // namespace

void check(VkResult r, const char* what) {
  if (r == VK_SUCCESS) return;
  throw Error(std::string(what) + " failed: " + resultName(r) + " (" + std::to_string(int(r)) + ")", Error::System);
}

void onValidationMessage(Context* ctx, bool error, const char* message) {
  {
    std::lock_guard<std::mutex> l(ctx->logMutex_);
    ++ctx->validationCount_;
    ctx->validationErrors_ += error;
    // Keep a bounded log: a runaway loop must not eat memory; the count stays exact.
    if (ctx->validationLog_.size() < 1000) ctx->validationLog_.emplace_back(message);
  }
  if (ctx->validationSink_) ctx->validationSink_(error, message);
}

std::vector<DeviceInfo> listDevices() {
  VkInstance instance = createInstance(false, nullptr);
  std::vector<DeviceInfo> out;
  try {
    out = describeAll(instance, physicalDevices(instance));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

uint32_t chooseDevice(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  if (devices.empty()) throw Error("no Vulkan devices found", Error::System);
  auto unsuitable = [&](const DeviceInfo& d) {
    return Error("device " + std::to_string(d.index) + " \"" + d.name + "\" (selected by \"" + selector +
                 "\") is not usable: " + (d.unsuitableReason.empty() ? "unsuitable" : d.unsuitableReason),
                 Error::Input);
  };
  if (selector.empty()) {
    const DeviceInfo* best = nullptr;
    for (const DeviceInfo& d : devices)
      if (d.suitable && (!best || typeRank(d.type) < typeRank(best->type))) best = &d;
    if (!best) throw Error("no usable Vulkan device (" + devices[0].name + ": " + devices[0].unsuitableReason + ")",
                           Error::System);
    return best->index;
  }
  if (std::all_of(selector.begin(), selector.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
      selector.size() < 9) {
    uint32_t i = uint32_t(std::stoul(selector));
    if (i >= devices.size())
      throw Error("device \"" + selector + "\": no such device index (" + std::to_string(devices.size()) +
                  " device" + (devices.size() == 1 ? "" : "s") + ")", Error::Input);
    if (!devices[i].suitable) throw unsuitable(devices[i]);
    return i;
  }
  const std::string needle = lower(selector);
  const DeviceInfo* firstMatch = nullptr;
  for (const DeviceInfo& d : devices) {
    if (lower(d.name).find(needle) == std::string::npos) continue;
    if (d.suitable) return d.index;
    if (!firstMatch) firstMatch = &d;
  }
  if (firstMatch) throw unsuitable(*firstMatch);
  std::string names;
  for (const DeviceInfo& d : devices) names += (names.empty() ? "" : ", ") + std::to_string(d.index) + ": " + d.name;
  throw Error("device \"" + selector + "\" matches no Vulkan device (have " + names + ")", Error::Input);
}

Context::Context(const ContextOptions& options) {
  validation_ = options.validation || envValidation();
  validationSink_ = options.validationSink;
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = debugCallback;
  mci.pUserData = this;
  instance_ = createInstance(validation_, &mci);
  // From here on the destructor does not run if we throw: clean up by hand.
  try {
    if (validation_) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      if (!create) throw Error("vkCreateDebugUtilsMessengerEXT not found", Error::System);
      check(create(instance_, &mci, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }
    const std::vector<VkPhysicalDevice> pds = physicalDevices(instance_);
    const std::vector<DeviceInfo> infos = describeAll(instance_, pds);
    const uint32_t index = chooseDevice(infos, options.device);
    physical_ = pds[index];
    info_ = infos[index];
    Probe p;
    p.query(physical_);
    properties_ = p.props;
    apiVersion_ = p.api;
    queueFamily_ = p.family;

    // Enable what the device supports, minus features that cost speed or change semantics.
    VkPhysicalDeviceFeatures2 f2 = p.f2;
    VkPhysicalDeviceFeatures& f = f2.features;
    f.robustBufferAccess = VK_FALSE;
    f.sparseBinding = f.sparseResidencyBuffer = f.sparseResidencyImage2D = f.sparseResidencyImage3D = VK_FALSE;
    f.sparseResidency2Samples = f.sparseResidency4Samples = f.sparseResidency8Samples = VK_FALSE;
    f.sparseResidency16Samples = f.sparseResidencyAliased = VK_FALSE;
    VkPhysicalDeviceVulkan11Features f11 = p.f11;
    f11.protectedMemory = VK_FALSE;
    VkPhysicalDeviceVulkan12Features f12 = p.f12;
    f12.bufferDeviceAddressCaptureReplay = f12.bufferDeviceAddressMultiDevice = VK_FALSE;
    VkPhysicalDeviceVulkan13Features f13 = p.f13;
    f13.robustImageAccess = VK_FALSE;
    VkPhysicalDeviceDynamicRenderingFeaturesKHR dyn = p.dyn;
    VkPhysicalDeviceSynchronization2FeaturesKHR sync2 = p.sync2;
    VkPhysicalDeviceShaderAtomicFloatFeaturesEXT af = p.atomicFloat;

    std::vector<const char*> exts{VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
    f2.pNext = &f11;
    f11.pNext = &f12;
    void** tail = &f12.pNext;
    if (apiVersion_ >= VK_API_VERSION_1_3) {
      *tail = &f13;
      tail = &f13.pNext;
    } else {
      exts.push_back(VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME);
      exts.push_back(VK_KHR_SYNCHRONIZATION_2_EXTENSION_NAME);
      *tail = &dyn;
      dyn.pNext = &sync2;
      tail = &sync2.pNext;
    }
    if (p.hasAtomicFloat) {
      exts.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
      *tail = &af;
      tail = &af.pNext;
    }
    if (p.hasConservative) exts.push_back(VK_EXT_CONSERVATIVE_RASTERIZATION_EXTENSION_NAME);
    *tail = nullptr;

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = queueFamily_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f2};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = uint32_t(exts.size());
    dci.ppEnabledExtensionNames = exts.data();
    check(vkCreateDevice(physical_, &dci, nullptr, &device_), "vkCreateDevice");
    for (const char* e : exts) extensions_.emplace_back(e);
    vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

    floatAtomicsBuffer_ = p.hasAtomicFloat && af.shaderBufferFloat32AtomicAdd;
    floatAtomicsImage_ = p.hasAtomicFloat && af.shaderImageFloat32AtomicAdd;
    floatAtomicsShared_ = p.hasAtomicFloat && af.shaderSharedFloat32AtomicAdd;
    int64_ = f.shaderInt64;
    int64Atomics_ = f12.shaderBufferInt64Atomics;
    float64_ = f.shaderFloat64;
    // lavapipe (Mesa 22.3.6, measured) accepts multiview with dynamic rendering but draws every
    // view into layer 0: report it unusable so callers use layered rendering (gl_Layer) instead.
    // The feature stays enabled on the device.
    multiview_ = f11.multiview && p.driverId != VK_DRIVER_ID_MESA_LLVMPIPE;
    independentBlend_ = f.independentBlend;
    vertexStores_ = f.vertexPipelineStoresAndAtomics;
    outputLayer_ = f12.shaderOutputLayer;
    multiDrawIndirect_ = f.multiDrawIndirect;
    scalarBlockLayout_ = f12.scalarBlockLayout;
    conservativeRaster_ = p.hasConservative;

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> qf(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, qf.data());
    timestamps_ = properties_.limits.timestampComputeAndGraphics && qf[queueFamily_].timestampValidBits > 0;
    timestampBits_ = timestamps_ ? qf[queueFamily_].timestampValidBits : 0;

    const bool core13 = apiVersion_ >= VK_API_VERSION_1_3;
    cmdPushDescriptorSet = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(
        vkGetDeviceProcAddr(device_, "vkCmdPushDescriptorSetKHR"));
    cmdBeginRendering = reinterpret_cast<PFN_vkCmdBeginRenderingKHR>(
        vkGetDeviceProcAddr(device_, core13 ? "vkCmdBeginRendering" : "vkCmdBeginRenderingKHR"));
    cmdEndRendering = reinterpret_cast<PFN_vkCmdEndRenderingKHR>(
        vkGetDeviceProcAddr(device_, core13 ? "vkCmdEndRendering" : "vkCmdEndRenderingKHR"));
    cmdPipelineBarrier2 = reinterpret_cast<PFN_vkCmdPipelineBarrier2KHR>(
        vkGetDeviceProcAddr(device_, core13 ? "vkCmdPipelineBarrier2" : "vkCmdPipelineBarrier2KHR"));
    if (!cmdPushDescriptorSet || !cmdBeginRendering || !cmdEndRendering || !cmdPipelineBarrier2)
      throw Error("vkGetDeviceProcAddr: missing push descriptor / dynamic rendering / synchronization2 entry points",
                  Error::System);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queueFamily_;
    check(vkCreateCommandPool(device_, &pci, nullptr, &pool_), "vkCreateCommandPool");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(device_, &fci, nullptr, &fence_), "vkCreateFence");
  } catch (...) {
    if (fence_) vkDestroyFence(device_, fence_, nullptr);
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
    if (device_) vkDestroyDevice(device_, nullptr);
    if (messenger_) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance_, messenger_, nullptr);
    }
    vkDestroyInstance(instance_, nullptr);
    throw;
  }
}

Context::~Context() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    vkDestroyFence(device_, fence_, nullptr);
    vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

std::vector<std::string> Context::takeValidationMessages() {
  std::lock_guard<std::mutex> l(logMutex_);
  std::vector<std::string> out;
  out.swap(validationLog_);
  return out;
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags flags) const {
  VkPhysicalDeviceMemoryProperties mp;
  vkGetPhysicalDeviceMemoryProperties(physical_, &mp);
  for (uint32_t i = 0; i < mp.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & flags) == flags) return i;
  std::ostringstream s;
  s << "no Vulkan memory type with properties 0x" << std::hex << flags << " in type bits 0x" << typeBits;
  throw Error(s.str(), Error::System);
}

void Context::submit(const std::function<void(VkCommandBuffer)>& record) {
  if (submitOwner_.load() == std::this_thread::get_id())
    throw Error("gpu::Context::submit called from inside a submit's record function", Error::System);
  std::lock_guard<std::mutex> lock(submitMutex_);
  struct Owner {
    std::atomic<std::thread::id>& o;
    explicit Owner(std::atomic<std::thread::id>& x) : o(x) { o.store(std::this_thread::get_id()); }
    ~Owner() { o.store(std::thread::id()); }
  } owner(submitOwner_);
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  check(vkAllocateCommandBuffers(device_, &ai, &cmd), "vkAllocateCommandBuffers");
  struct Free {
    VkDevice d; VkCommandPool p; VkCommandBuffer c;
    ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
  } freeGuard{device_, pool_, cmd};
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
  record(cmd);
  // Device writes -> host reads of mapped memory after the fence wait.
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0,
                       nullptr);
  check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  check(vkQueueSubmit(queue_, 1, &si, fence_), "vkQueueSubmit");
  VkResult w = vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX);
  VkResult r = vkResetFences(device_, 1, &fence_);
  check(w, "vkWaitForFences");
  check(r, "vkResetFences");
}

std::shared_ptr<Context> createContext(const ContextOptions& options) {
  return std::make_shared<Context>(options);
}

std::string deviceName(const Context& context) { return context.info().name; }

uint64_t validationMessageCount(const Context& context) { return context.validationMessages(); }

uint64_t validationErrorCount(const Context& context) { return context.validationErrors(); }

DeviceMemory deviceMemory(const Context& context) {
  VkPhysicalDeviceMemoryProperties mp;
  vkGetPhysicalDeviceMemoryProperties(context.physicalDevice(), &mp);
  DeviceMemory m;
  for (uint32_t i = 0; i < mp.memoryHeapCount; ++i)
    if (mp.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) m.heapBytes = std::max<uint64_t>(m.heapBytes, mp.memoryHeaps[i].size);
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(context.physicalDevice(), &props);
  m.hostMemory = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  return m;
}

}  // namespace radatlas::gpu
