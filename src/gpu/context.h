// Internal GPU layer: the complete Context and RAII wrappers over Vulkan objects.
// Every stage that uses the GPU includes this. Conventions:
//  - Vulkan 1.2+ core, dynamic rendering (VK_KHR_dynamic_rendering), push descriptors
//    (VK_KHR_push_descriptor): pipelines are bound and their descriptors pushed per dispatch/draw,
//    so there are no descriptor pools or sets to manage.
//  - Buffers live in host-visible, coherent memory (lavapipe has one heap; on discrete GPUs this is
//    BAR/system memory, adequate for our sizes) and are mapped persistently.
//  - Images are device-local; Image::upload / Image::download go through a staging buffer.
//  - maxStorageBufferRange may be 128 MiB (lavapipe): chunk bigger data.
//  - Shaders come from radatlas::shaders::get(name) (embedded SPIR-V, see shaders/).
#pragma once
#include <cstdint>
#include <cstring>
#include <atomic>
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <vulkan/vulkan.h>

#include "radatlas/common.h"
#include "radatlas/gpu.h"

namespace radatlas::shaders {
/// Embedded SPIR-V words of shaders/<name> (e.g. "raster_count.frag"); empty span if unknown.
std::span<const uint32_t> get(std::string_view name);
}  // namespace radatlas::shaders

namespace radatlas::gpu {

/// Throws Error(System) naming `what` when r != VK_SUCCESS.
void check(VkResult r, const char* what);

class Context {
 public:
  explicit Context(const ContextOptions& options);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const DeviceInfo& info() const { return info_; }
  bool timestampsSupported() const { return timestamps_; }
  double timestampPeriodNs() const { return properties_.limits.timestampPeriod; }
  /// Valid bits of the queue's timestamps (64 on lavapipe; 0 when unsupported).
  uint32_t timestampValidBits() const { return timestampBits_; }
  bool validationEnabled() const { return validation_; }
  /// Validation warnings and errors seen since the context was created (never decreases).
  uint64_t validationMessages() const { std::lock_guard<std::mutex> l(logMutex_); return validationCount_; }
  /// Those of error severity.
  uint64_t validationErrors() const { std::lock_guard<std::mutex> l(logMutex_); return validationErrors_; }
  /// The messages seen since the last call (cleared by the call).
  std::vector<std::string> takeValidationMessages();

  /// Records commands with `record` into a fresh primary command buffer, submits it and waits.
  /// Use one call for many dispatches/draws: never one submit per small item. A final barrier
  /// makes every device write visible to the host, so mapped Buffers can be read right after.
  /// Thread-safe (serialised by a mutex); not re-entrant: calling submit from inside `record`
  /// throws Error instead of deadlocking.
  /// If `record` throws, nothing is submitted and the exception propagates.
  void submit(const std::function<void(VkCommandBuffer)>& record);

  uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags flags) const;
  PFN_vkCmdPushDescriptorSetKHR cmdPushDescriptorSet = nullptr;
  PFN_vkCmdBeginRenderingKHR cmdBeginRendering = nullptr;
  PFN_vkCmdEndRenderingKHR cmdEndRendering = nullptr;
  /// vkCmdPipelineBarrier2 (core 1.3 or VK_KHR_synchronization2); imageBarrier/memoryBarrier use
  /// the 1.0 call, this is for callers that want finer stages.
  PFN_vkCmdPipelineBarrier2KHR cmdPipelineBarrier2 = nullptr;

  // What was enabled on the device (each only when the device supports it; lavapipe has all
  // but conservative rasterisation). Required and always on: geometryShader,
  // fragmentStoresAndAtomics, dynamic rendering, synchronization2, push descriptors.
  /// Device API version actually used: min(device, 1.3).
  uint32_t apiVersion() const { return apiVersion_; }
  /// VK_EXT_shader_atomic_float shaderBufferFloat32AtomicAdd (atomicAdd on float in SSBOs).
  bool hasFloatAtomics() const { return floatAtomicsBuffer_; }
  /// VK_EXT_shader_atomic_float shaderImageFloat32AtomicAdd (imageAtomicAdd on r32f images).
  bool hasImageFloatAtomics() const { return floatAtomicsImage_; }
  /// VK_EXT_shader_atomic_float shaderSharedFloat32AtomicAdd.
  bool hasSharedFloatAtomics() const { return floatAtomicsShared_; }
  bool hasInt64() const { return int64_; }                        // shaderInt64
  bool hasInt64Atomics() const { return int64Atomics_; }          // shaderBufferInt64Atomics
  bool hasFloat64() const { return float64_; }                    // shaderFloat64
  /// Multiview that actually works with dynamic rendering. False on lavapipe (Mesa 22.3 routes
  /// every view to layer 0): use layered rendering with gl_Layer (hasShaderOutputLayer) there.
  bool hasMultiview() const { return multiview_; }
  bool hasIndependentBlend() const { return independentBlend_; }
  bool hasVertexStoresAndAtomics() const { return vertexStores_; } // vertexPipelineStoresAndAtomics
  bool hasShaderOutputLayer() const { return outputLayer_; }      // gl_Layer from vertex shaders
  bool hasMultiDrawIndirect() const { return multiDrawIndirect_; }
  bool hasScalarBlockLayout() const { return scalarBlockLayout_; }
  /// VK_EXT_conservative_rasterization is present (enabled, but CounterRaster does not rely on it).
  bool hasConservativeRasterization() const { return conservativeRaster_; }
  /// Device extensions that were enabled.
  const std::vector<std::string>& enabledExtensions() const { return extensions_; }

 private:
  friend void onValidationMessage(Context*, bool, const char*);
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queueFamily_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties_{};
  DeviceInfo info_;
  bool timestamps_ = false, validation_ = false;
  uint64_t validationCount_ = 0, validationErrors_ = 0;
  std::function<void(bool, const std::string&)> validationSink_;
  std::vector<std::string> validationLog_;
  mutable std::mutex logMutex_;
  std::mutex submitMutex_;
  std::atomic<std::thread::id> submitOwner_{};
  uint32_t timestampBits_ = 0;
  uint32_t apiVersion_ = 0;
  bool floatAtomicsBuffer_ = false, floatAtomicsImage_ = false, floatAtomicsShared_ = false;
  bool int64_ = false, int64Atomics_ = false, float64_ = false, multiview_ = false, independentBlend_ = false;
  bool vertexStores_ = false, outputLayer_ = false, multiDrawIndirect_ = false, scalarBlockLayout_ = false;
  bool conservativeRaster_ = false;
  std::vector<std::string> extensions_;
};

/// A buffer in host-visible coherent memory, persistently mapped. Move-only.
/// A size of 0 is allowed (4 bytes are allocated behind it so the handle stays valid).
/// Only the usages asked for are set: the validation layer reports a buffer bound as something
/// it was not created for.
class Buffer {
 public:
  Buffer() = default;
  Buffer(Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage);
  /// Sets every byte to 0 (host write; do it between submissions).
  void zero() { if (mapped_) std::memset(mapped_, 0, size_t(size_)); }
  ~Buffer();
  Buffer(Buffer&&) noexcept;
  Buffer& operator=(Buffer&&) noexcept;
  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  void* data() const { return mapped_; }
  template <class T> T* as() const { return static_cast<T*>(mapped_); }
  /// Host copy into the mapped memory; Error when [offset, offset+bytes) is outside the buffer.
  void write(const void* src, size_t bytes, size_t offset = 0) {
    checkRange(bytes, offset);
    if (bytes) std::memcpy((char*)mapped_ + offset, src, bytes);
  }
  template <class T> void write(std::span<const T> v, size_t offset = 0) { write(v.data(), v.size_bytes(), offset); }
  template <class T> std::vector<T> read(size_t count, size_t offset = 0) const {
    checkRange(count * sizeof(T), offset);
    std::vector<T> v(count);
    if (count) std::memcpy(v.data(), (const char*)mapped_ + offset, count * sizeof(T));
    return v;
  }
 private:
  void checkRange(size_t bytes, size_t offset) const {
    if (offset > size_ || bytes > size_ - offset)
      throw Error("gpu::Buffer: " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset) +
                  " outside a buffer of " + std::to_string(size_), Error::System);
  }
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

/// A device-local 2D image (optionally layered / mipmapped) with a full view (2D for one layer,
/// 2D_ARRAY otherwise). TRANSFER_SRC and TRANSFER_DST are always added to `usage` so upload and
/// download work on any image. Move-only.
class Image {
 public:
  Image() = default;
  Image(Context& ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
        uint32_t layers = 1, uint32_t mipLevels = 1, VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT);
  ~Image();
  Image(Image&&) noexcept;
  Image& operator=(Image&&) noexcept;
  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }
  VkFormat format() const { return format_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t layers() const { return layers_; }
  uint32_t mipLevels() const { return mips_; }
  /// A view of one mip level / layer range (owned by the image, created on first use).
  VkImageView viewOf(uint32_t mip, uint32_t baseLayer = 0, uint32_t layerCount = 1);
  /// Layout tracking is the caller's: `layout` is what the image is in when the call starts;
  /// the image is left in `layout` afterwards (upload from UNDEFINED leaves it in GENERAL).
  /// Bytes are tightly packed, layer after layer, of mip level `mip`; size must be exactly
  /// max(1,w>>mip) * max(1,h>>mip) * layers * formatSize (else Error). One submission each.
  void upload(Context& ctx, const void* bytes, size_t size, VkImageLayout layout, uint32_t mip = 0);
  std::vector<uint8_t> download(Context& ctx, VkImageLayout layout, uint32_t mip = 0);
 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkImage image_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  std::vector<std::pair<uint64_t, VkImageView>> subviews_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  uint32_t width_ = 0, height_ = 0, layers_ = 1, mips_ = 1;
};

/// Bytes per texel of the formats we use (R32_UINT, R32_SFLOAT, RGBA32F, RGBA16F, RGBA8, D32...).
uint32_t formatSize(VkFormat format);

/// Image layout transition + memory barrier covering all mips and layers.
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                  VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT);
/// Full memory barrier (all commands -> all commands). Coarse on purpose: our passes are few.
void memoryBarrier(VkCommandBuffer cmd);

/// One descriptor pushed with vkCmdPushDescriptorSetKHR, at binding = its position in the list.
struct Binding {
  VkDescriptorType type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  VkBuffer buffer = VK_NULL_HANDLE; VkDeviceSize offset = 0, range = VK_WHOLE_SIZE;
  VkImageView view = VK_NULL_HANDLE; VkImageLayout layout = VK_IMAGE_LAYOUT_GENERAL;
  VkSampler sampler = VK_NULL_HANDLE;
  static Binding storage(const Buffer& b, VkDeviceSize offset = 0, VkDeviceSize range = VK_WHOLE_SIZE);
  static Binding uniform(const Buffer& b, VkDeviceSize offset = 0, VkDeviceSize range = VK_WHOLE_SIZE);
  static Binding storageImage(VkImageView v);
  static Binding sampled(VkImageView v, VkSampler s, VkImageLayout l = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
};

/// A compute pipeline over an embedded shader. Descriptor bindings 0..n-1 in set 0 have the
/// given types; push constants are `pushBytes` long.
class ComputePipeline {
 public:
  ComputePipeline() = default;
  ComputePipeline(Context& ctx, std::string_view shader, std::vector<VkDescriptorType> bindings,
                  uint32_t pushBytes = 0);
  ~ComputePipeline();
  ComputePipeline(ComputePipeline&&) noexcept;
  ComputePipeline& operator=(ComputePipeline&&) noexcept;
  /// Binds, pushes descriptors and constants (`push` may be null: none pushed), dispatches (x,y,z)
  /// groups (nothing dispatched when a count is 0). Bindings must match the declared types.
  void dispatch(VkCommandBuffer cmd, const std::vector<Binding>& bindings, const void* push,
                uint32_t x, uint32_t y = 1, uint32_t z = 1) const;
  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
 private:
  Context* ctx_ = nullptr;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorType> types_;
  uint32_t pushBytes_ = 0;
};

/// What a graphics pipeline needs; everything not named here is the usual default
/// (triangle list, no culling, fill, one sample, dynamic viewport and scissor).
struct GraphicsDesc {
  std::string vertex, geometry, fragment;          // shader names; geometry may be ""
  std::vector<VkVertexInputBindingDescription> vertexBindings;
  std::vector<VkVertexInputAttributeDescription> vertexAttributes;
  std::vector<VkFormat> colorFormats;              // dynamic-rendering attachments
  std::vector<bool> blendAdd;                      // per colour attachment: additive blending (else none)
  VkFormat depthFormat = VK_FORMAT_UNDEFINED;      // UNDEFINED: no depth
  bool depthTest = true, depthWrite = true;
  VkCompareOp depthCompare = VK_COMPARE_OP_LESS;
  VkCullModeFlags cull = VK_CULL_MODE_NONE;
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  uint32_t viewMask = 0;                           // multiview (0 = off)
  std::vector<VkDescriptorType> bindings;          // set 0, pushed
  VkShaderStageFlags bindingStages = VK_SHADER_STAGE_ALL_GRAPHICS;
  uint32_t pushBytes = 0;                          // push constants, all graphics stages
};

class GraphicsPipeline {
 public:
  GraphicsPipeline() = default;
  GraphicsPipeline(Context& ctx, const GraphicsDesc& desc);
  ~GraphicsPipeline();
  GraphicsPipeline(GraphicsPipeline&&) noexcept;
  GraphicsPipeline& operator=(GraphicsPipeline&&) noexcept;
  /// Binds the pipeline, pushes descriptors (may be empty) and sets viewport+scissor.
  void bind(VkCommandBuffer cmd, const std::vector<Binding>& bindings, uint32_t width, uint32_t height,
            float x = 0, float y = 0) const;
  void pushConstants(VkCommandBuffer cmd, const void* data, uint32_t bytes, uint32_t offset = 0) const;
  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
 private:
  Context* ctx_ = nullptr;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorType> types_;
  uint32_t pushBytes_ = 0;
};

/// Dynamic rendering scope: begins rendering into the given colour views (+ optional depth),
/// clearing them when `clear` is set. Layouts must be COLOR/DEPTH_ATTACHMENT_OPTIMAL or GENERAL.
struct RenderTarget {
  std::vector<VkImageView> colors;
  std::vector<VkClearValue> clearColors;   // per colour; empty = load
  VkImageView depth = VK_NULL_HANDLE;
  float clearDepth = 1.0f;
  bool loadDepth = false;                  // keep the depth contents instead of clearing to clearDepth
  VkImageLayout depthLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  uint32_t width = 0, height = 0, layerCount = 1, viewMask = 0;
  VkImageLayout colorLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
};
void beginRendering(Context& ctx, VkCommandBuffer cmd, const RenderTarget& target);
void endRendering(Context& ctx, VkCommandBuffer cmd);

/// A RAII sampler (linear or nearest, clamp-to-edge, all mips).
class Sampler {
 public:
  Sampler() = default;
  Sampler(Context& ctx, bool linear, bool mipmaps);
  ~Sampler();
  Sampler(Sampler&&) noexcept;
  Sampler& operator=(Sampler&&) noexcept;
  VkSampler handle() const { return sampler_; }
 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkSampler sampler_ = VK_NULL_HANDLE;
};

/// GPU timestamps (no-ops returning 0 when unsupported). reset() once at the start of the
/// submission (outside rendering), write() inside it; seconds(i, j) after it completed: the
/// non-negative time from timestamp i to timestamp j (both must have been written).
class Timer {
 public:
  Timer(Context& ctx, uint32_t count = 64);
  ~Timer();
  Timer(const Timer&) = delete;
  Timer& operator=(const Timer&) = delete;
  void reset(VkCommandBuffer cmd);
  void write(VkCommandBuffer cmd, uint32_t index);
  double seconds(uint32_t from, uint32_t to);
 private:
  Context* ctx_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  uint32_t count_;
};

}  // namespace radatlas::gpu
