# Sourced by validate_depth_pace.sh and validate_burgers.sh: the sensor series of the depth scene
# tests/validation/gyratory_depth.toml (four 12 mm sensors round the axis, 25 mm off it, at four angles).
#   depth_series full    its own sensors d15, d38, d62, d85 at depths 0.15 to 0.85, into runs/depth_pace
#   depth_series upper   sensors u10, u20, u30, u40 at depths 0.10 to 0.40 (the specimen's upper part, where seed
#                        000 saw the rotation fall with height above 4 cm), into runs/depth_upper
# scripts/depth_pace.py names the same series' folders and sensors (its SERIES): change both together.
# It sets series_out (the run folder) and series_sets (the pavedem --set arguments).
depth_series() {
  series_sets=()
  case $1 in
    full) series_out=runs/depth_pace ;;
    upper)
      series_out=runs/depth_upper
      local k d
      for k in 0 1 2 3; do
        d=$((k + 1))0
        series_sets+=(--set "sensor[$k].name=u$d" --set "sensor[$k].depth=0.$d")
      done
      ;;
    *) echo "SERIES must be full or upper, not '$1'" >&2; return 2 ;;
  esac
}
