# Colour calibration (Qt-free): pingpose-calibrate-colour and ground stations use it.
add_library(pingpose_colour_calib STATIC src/colour_calibration.cpp)
target_include_directories(pingpose_colour_calib PUBLIC include)
target_link_libraries(pingpose_colour_calib PUBLIC pingpose_estimator opencv_core PRIVATE opencv_imgproc)
