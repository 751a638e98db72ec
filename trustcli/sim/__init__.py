"""The patrol simulator on pymunk: the world of the paper's §5.1 with its two operators."""
