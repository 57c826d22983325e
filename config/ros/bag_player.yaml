# Defaults of the bag_player node (`bag` has no default: the bag to play).
/**:
  ros__parameters:
    rate: 1.0                  # playback speed (2.0: twice as fast)
    loop: false                # start over at the end
    publish_clock: false       # publish /clock from the recorded times
    start_offset_s: 0.0        # skip the first seconds of the bag
    topics: [""]               # only these topics (empty: all)
    remap: [""]                # FROM:=TO topic renames
    wait_for_subscribers: 0    # hold playback until every topic has this many subscribers
