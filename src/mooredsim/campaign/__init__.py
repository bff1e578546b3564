"""mooredsim.campaign: the measurement-campaign format, its loader and checker, the writer,
and the IMU sensor model (``docs/measurements.md``)."""

from mooredsim.campaign.check import blocking_problems, check_campaign
from mooredsim.campaign.format import Campaign, CampaignError, Problem, make_record
from mooredsim.campaign.load import load_campaign
from mooredsim.campaign.sensor import imu_channels, imu_measure, sensor_transfer
from mooredsim.campaign.write import write_campaign

__all__ = ["Campaign", "CampaignError", "Problem", "blocking_problems", "check_campaign", "imu_channels", "imu_measure",
           "load_campaign", "make_record", "sensor_transfer", "write_campaign"]
