# The workpiece as a z-map raster (docs/workpiece.md): tool sweep, engagement query, volumes.
# OpenCV (core, imgproc) is public: the raster is a cv::Mat1f in the API.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

drivecal_module(workpiece
  SOURCES
    src/height_field.cpp
    src/engagement.cpp
    src/sweep_kernels.cpp
  PUBLIC_DEPS drivecal::cutting drivecal::core Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(drivecal_workpiece SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
