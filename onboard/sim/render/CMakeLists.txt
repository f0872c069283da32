add_library(pingpose_render STATIC
  src/renderer.cpp
  src/textures.cpp
  src/planar_target.cpp
  src/camera_effects.cpp
)
target_include_directories(pingpose_render PUBLIC include PRIVATE src)
target_link_libraries(pingpose_render PUBLIC pingpose_common Eigen3::Eigen ${OpenCV_LIBS})
# Lets the per-pixel sqrt of the noise model vectorise (no errno side effect).
target_compile_options(pingpose_render PRIVATE -fno-math-errno)

add_executable(pingpose_render_speed tools/render_speed.cpp)
target_link_libraries(pingpose_render_speed PRIVATE pingpose_render)
