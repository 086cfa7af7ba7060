"""The one error a verb raises for bad input (imported without rclpy)."""


class CommandError(Exception):
    """What the command prints on stderr before it exits with status 1."""
