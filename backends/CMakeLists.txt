add_library(hg_backends STATIC
  backends.cpp
  cpu/cpu_device.cpp)
target_link_libraries(hg_backends PUBLIC hg_kernels hg_engine)
target_compile_definitions(hg_backends PUBLIC
  HG_HAVE_VULKAN=${HG_HAVE_VULKAN} HG_HAVE_OPENCL=${HG_HAVE_OPENCL})
if(HG_HAVE_VULKAN)
  target_sources(hg_backends PRIVATE vulkan/vulkan_device.cpp)
  target_link_libraries(hg_backends PRIVATE Vulkan::Vulkan)
endif()
if(HG_HAVE_OPENCL)
  target_sources(hg_backends PRIVATE opencl/opencl_device.cpp)
  target_compile_definitions(hg_backends PRIVATE CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(hg_backends PRIVATE OpenCL::OpenCL)
endif()
