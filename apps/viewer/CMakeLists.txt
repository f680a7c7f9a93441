# The viewer's window (`octrace view`): GLFW 3.3, OpenGL and Dear ImGui from Debian's
# libimgui-dev, whose static library carries ImGui's GLFW and OpenGL 2 backends. An optional part:
# without them everything else builds and `octrace view` says what was missing. The viewer's
# window-free part (camera motions, the session that renders the panel's settings) is compiled into
# octrace_cli (../CMakeLists.txt) and always built and tested.
find_package(glfw3 3.3 QUIET)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL QUIET)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
endif()
set(missing "")
if(CMAKE_DISABLE_FIND_PACKAGE_glfw3)
  list(APPEND missing "GLFW (disabled by CMAKE_DISABLE_FIND_PACKAGE_glfw3)")
elseif(NOT TARGET glfw)
  list(APPEND missing "GLFW 3.3 (libglfw3-dev)")
endif()
if(NOT TARGET OpenGL::GL)
  list(APPEND missing "OpenGL (libgl-dev)")
endif()
if(NOT TARGET PkgConfig::IMGUI)
  list(APPEND missing "Dear ImGui (libimgui-dev)")
endif()
if(missing STREQUAL "")
  message(STATUS "octrace: building the viewer window (GLFW ${glfw3_VERSION}, ImGui ${IMGUI_VERSION})")
  add_library(octrace_view_window STATIC view_window.cpp render_thread.cpp)
  # octrace_cli and this library call each other (the command opens the window, the window renders
  # through the session); CMake repeats such a cycle of static libraries on the link line.
  target_link_libraries(octrace_view_window PUBLIC octrace_cli PRIVATE glfw OpenGL::GL PkgConfig::IMGUI Threads::Threads)
  target_compile_options(octrace_view_window PRIVATE ${OCTRACE_HOST_FP_FLAGS} -Wall -Wextra)
  set(OCTRACE_HAVE_VIEWER_WINDOW 1 PARENT_SCOPE)
  # CUDA-OpenGL interop (docs/viewer.md): with the CUDA backend built, the window registers its
  # pixel buffer object with CUDA and the backend writes the frame into it on the device. Without
  # it the viewer uploads the host image, and says so at run time.
  if(TARGET octrace_backend_cuda)
    find_package(CUDAToolkit QUIET)  # its targets are local to backends/cuda
  endif()
  if(TARGET octrace_backend_cuda AND TARGET CUDA::cudart_static)
    target_sources(octrace_view_window PRIVATE gl_cuda_interop.cpp)
    target_link_libraries(octrace_view_window PRIVATE CUDA::cudart_static)
    target_compile_definitions(octrace_view_window PRIVATE OCTRACE_HAVE_CUDA_GL_INTEROP=1)
    message(STATUS "octrace: viewer with CUDA-OpenGL interop (the CUDA backend renders into the "
                   "window's pixel buffer)")
  else()
    target_compile_definitions(octrace_view_window PRIVATE OCTRACE_HAVE_CUDA_GL_INTEROP=0)
    message(STATUS "octrace: viewer without CUDA-OpenGL interop (no CUDA backend in this build); "
                   "frames are uploaded from host memory")
  endif()
else()
  string(REPLACE ";" ", " missing "${missing}")
  message(STATUS "octrace: viewer window not built, missing: ${missing}; `octrace view` will say so")
  set(OCTRACE_HAVE_VIEWER_WINDOW 0 PARENT_SCOPE)
endif()
