"""Launch files of the wheelleg graph (``launch/``) and the launch-free pieces they share."""
