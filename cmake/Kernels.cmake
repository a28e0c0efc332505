# hg_kernel_family(NAME <family> GLSL_KERNELS <kernel>... [OPENCL])
# For each kernel K of family F, compiles kernels/F/F.comp with -DKERNEL_<K upper> to SPIR-V
# and writes F/F_K.spv.h (array hg_spv_F_K); with OPENCL, embeds kernels/F/F.cl with its
# includes resolved as F/F.cl.h (array hg_cl_F). Adds the headers to target hg_kernel_blobs.
function(hg_kernel_family)
  cmake_parse_arguments(ARG "OPENCL" "NAME" "GLSL_KERNELS" ${ARGN})
  set(src_dir "${PROJECT_SOURCE_DIR}/kernels/${ARG_NAME}")
  set(out_dir "${PROJECT_BINARY_DIR}/generated/${ARG_NAME}")
  file(MAKE_DIRECTORY "${out_dir}")
  file(GLOB deps "${src_dir}/*.h" "${PROJECT_SOURCE_DIR}/kernels/common/*.h")
  set(outputs)
  if(HG_GLSLANG)
    foreach(k IN LISTS ARG_GLSL_KERNELS)
      string(TOUPPER "${k}" K)
      set(out "${out_dir}/${ARG_NAME}_${k}.spv.h")
      add_custom_command(
        OUTPUT "${out}"
        COMMAND ${HG_GLSLANG} --quiet -V --target-env vulkan1.1 -DKERNEL_${K}
                -I${PROJECT_SOURCE_DIR}/kernels --vn hg_spv_${ARG_NAME}_${k}
                -o "${out}" "${src_dir}/${ARG_NAME}.comp"
        DEPENDS "${src_dir}/${ARG_NAME}.comp" ${deps}
        COMMENT "GLSL -> SPIR-V ${ARG_NAME}.${k}"
        VERBATIM)
      list(APPEND outputs "${out}")
    endforeach()
  endif()
  if(ARG_OPENCL)
    set(out "${out_dir}/${ARG_NAME}.cl.h")
    add_custom_command(
      OUTPUT "${out}"
      COMMAND ${CMAKE_COMMAND} -DINPUT=${src_dir}/${ARG_NAME}.cl -DOUTPUT=${out}
              -DVAR=hg_cl_${ARG_NAME} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/kernels
              -P ${PROJECT_SOURCE_DIR}/cmake/embed_opencl.cmake
      DEPENDS "${src_dir}/${ARG_NAME}.cl" ${deps} ${PROJECT_SOURCE_DIR}/cmake/embed_opencl.cmake
      COMMENT "Embedding OpenCL C ${ARG_NAME}.cl"
      VERBATIM)
    list(APPEND outputs "${out}")
  endif()
  set_property(GLOBAL APPEND PROPERTY HG_KERNEL_BLOBS ${outputs})
endfunction()
