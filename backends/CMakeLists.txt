add_library(hg_backends SHARED
  backends.cpp
  cpu/cpu_device.cpp)
target_link_libraries(hg_backends PUBLIC hg_kernels hg_engine PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(hg_backends PUBLIC
  HG_HAVE_VULKAN=${HG_HAVE_VULKAN} HG_HAVE_OPENCL=${HG_HAVE_OPENCL})

# The GPU backends are loaded with dlopen by createDevice(); the executables do not link them
# (the backend tests do, to reach backend-specific functions).
if(HG_HAVE_VULKAN)
  add_library(hg_backend_vulkan SHARED vulkan/vulkan_device.cpp)
  target_link_libraries(hg_backend_vulkan PUBLIC hg_backends PRIVATE Vulkan::Vulkan)
endif()
if(HG_HAVE_OPENCL)
  add_library(hg_backend_opencl SHARED opencl/opencl_device.cpp)
  target_compile_definitions(hg_backend_opencl PRIVATE CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(hg_backend_opencl PUBLIC hg_backends PRIVATE OpenCL::OpenCL)
endif()

# Programs that create devices depend on this so the modules are built before they run.
add_custom_target(hg_backend_modules)
if(HG_HAVE_VULKAN)
  add_dependencies(hg_backend_modules hg_backend_vulkan)
endif()
if(HG_HAVE_OPENCL)
  add_dependencies(hg_backend_modules hg_backend_opencl)
endif()
