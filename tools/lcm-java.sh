# Sourced by tools/lcm-spy and tools/lcm-logplayer-gui: LCM's Java tools with mpcde's buses.
# Debian's wrappers in /usr/bin pass -Xincgc, which Java 17 refuses, so these call java directly.
#   bus_url_from_args NAME ARGS...  sets $url from --drone N | --world | --url URL [--base-port P],
#                                   $bus to the drone's id, "world" or "" (for --url), and $rest
#                                   to the arguments left; exits 2 on a bad one.
lcm_classpath=/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar

bus_url_from_args() {
  local name=$1 base_port=7670 group=239.255.76.67
  shift
  url=""
  bus=""
  rest=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --drone) bus=${2:?--drone needs an id}; shift 2 ;;
      --world) bus=world; shift ;;
      --base-port) base_port=${2:?--base-port needs a port}; shift 2 ;;
      --url) url=${2:?--url needs a URL}; shift 2 ;;
      --*) echo "$name: unknown option '$1' (see the header of $0)" >&2; exit 2 ;;
      *) rest+=("$1"); shift ;;
    esac
  done
  case "$bus" in
    "") ;;
    world) url="udpm://$group:$base_port?ttl=0" ;;
    *[!0-9]*) echo "$name: --drone takes a number, not '$bus'" >&2; exit 2 ;;
    *) url="udpm://$group:$((base_port + bus))?ttl=0" ;;
  esac
  [ -n "$url" ] || { echo "$name: give --drone N, --world or --url URL" >&2; exit 2; }
}
