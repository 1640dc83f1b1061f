"""Many belts over MQTT (firmware/MQTT.md): topics and payloads, the installation file,
mosquitto's config, the belt agent, the fleet client, the multi-camera coordinator, the
simulated over-the-air store."""

from flyingbelt.fleet.installation import Belt, Camera, Installation, load_installation

__all__ = ["Belt", "Camera", "Installation", "load_installation"]
