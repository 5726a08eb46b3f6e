# The Schoenflies CDPR stack on the industrial PC.
#
#   cd docker && docker compose build
#   docker compose up stack                     # sim:=auto (hardware if can0.. are up)
#   SIM=true docker compose up stack            # force the simulated drive
#   RECORD=true docker compose up stack         # also record a bag into ./recordings
#   AUTOSTART=true docker compose up stack      # drive bridge: configure + activate (homed)
#   docker compose run --rm test                # colcon build + colcon test + system tests
#
# SocketCAN interfaces are network interfaces: host networking gives the
# container access to them. Bring them up on the HOST first, e.g.
#   sudo ip link set can0 up type can bitrate 1000000   (and can1, can2, can3)
services:
  stack:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: cdpr:jazzy
    network_mode: host          # DDS discovery on the PC's network + the CAN interfaces
    ipc: host                   # shared-memory transport between processes
    cap_add:
      - SYS_NICE                # SCHED_FIFO for the 1 kHz loops
      - NET_ADMIN               # only needed to bring CAN interfaces up from inside
    ulimits:
      rtprio: 99
      memlock: -1               # mlockall of the real-time threads
    environment:
      - ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}
      - RMW_IMPLEMENTATION=rmw_cyclonedds_cpp
      - CDPR_RECORDINGS=/recordings
      - DISPLAY=${DISPLAY:-}
    volumes:
      - ./recordings:/recordings
      - ./homing:/root/.cdpr      # homing calibration of the drive bridge survives restarts
      - /tmp/.X11-unix:/tmp/.X11-unix:ro
    devices: []                 # add /dev/ttyUSB0:/dev/ttyUSB0 for the LPMS-IG1 over serial
    restart: "no"
    command: >
      ros2 launch cdpr_bringup cdpr.launch.py
      sim:=${SIM:-auto} record:=${RECORD:-false} rviz:=${RVIZ:-false}
      can_interface:=${CAN_INTERFACE:-} autostart:=${AUTOSTART:-false} bag_dir:=/recordings
  test:
    image: cdpr:jazzy
    build:
      context: ..
      dockerfile: docker/Dockerfile
    network_mode: host            # the system tests keep DDS on 127.0.0.1 (colcon_test.sh)
    cap_add:
      - SYS_NICE
    ulimits:
      rtprio: 99
      memlock: -1
    volumes:
      - ./recordings:/recordings
    command: ["colcon-test"]
