# icv_hardware: frame sources (image folders, videos, yarpdatadumper recordings, live cameras and stream
# URLs), stereo pairing, real-time pacing, a dataDumper writer and the YARP wire codec (src/yarp).
# Knows nothing of filters: it must not depend on cgpip or the runtime.
icv_library(icv_hardware hardware
  src/natural_sort.cpp
  src/image_file.cpp
  src/open_source.cpp
  src/dir_source.cpp
  src/video_source.cpp
  src/reconnect.cpp
  src/datadumper_reader.cpp
  src/datadumper_writer.cpp
  src/stereo.cpp
  src/pacer.cpp
  src/encoder_log.cpp
  src/yarp/byte_io.cpp
  src/yarp/bottle.cpp
  src/yarp/bottle_text.cpp
  src/yarp/wire.cpp
  src/yarp/stream.cpp
  src/yarp/image.cpp
  src/yarp/socket.cpp
  src/yarp/name_server.cpp
  src/yarp/connection.cpp
  src/yarp/port.cpp
  src/yarp/port_admin.cpp
  src/yarp/input_port.cpp
  src/yarp/image_source.cpp
  src/yarp/encoder_reader.cpp
  src/yarp/rpc_client.cpp)
target_include_directories(icv_hardware SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(icv_hardware PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
  Threads::Threads)
