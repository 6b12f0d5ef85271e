"""Collection of grasp data sets: `python -m mogx.collect` (mogx.collect.command says how to run it).

    run         what a run is (RunConfig) and each stream's configs
    store       DIR on disk: part files, run state, index
    shards      where shards run (ShardSource), the engine spec and this process's source
    ray_shards  the Ray cluster's source (--ray)
    schedule    the loop that advances every stream together; progress: what it shows
    command     the command line
"""
