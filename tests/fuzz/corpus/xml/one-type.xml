<?xml version="1.0" ?>
<System openmmVersion="7.7" type="System" version="1">
	<PeriodicBoxVectors>
		<A x="2" y="0" z="0"/>
		<B x="0" y="2" z="0"/>
		<C x="0" y="0" z="2"/>
	</PeriodicBoxVectors>
	<Particles>
		<Particle mass="1"/>
		<Particle mass="1"/>
		<Particle mass="1"/>
		<Particle mass="1"/>
	</Particles>
	<Constraints/>
	<Forces>
		<Force cutoff=".6" forceGroup="0" includeSelfDensity="1" method="1" name="CustomDensityForce" type="CustomDensityForce" version="1">
			<EmbeddingFunctions>
				<Setting expression="0.5*(rho-1)^2" type="-1"/>
			</EmbeddingFunctions>
			<DensityFunctions>
				<Setting expression="lucy3d(r,0.6)" typeI="-1" typeJ="-1"/>
			</DensityFunctions>
			<PairFunctions>
				<Setting expression="0.1*lucy3d(r,0.6)" typeI="-1" typeJ="-1"/>
			</PairFunctions>
			<GlobalParameters/>
			<EnergyParameterDerivatives/>
			<Functions/>
			<Particles>
				<Particle m="1" type="0"/>
				<Particle m="1" type="0"/>
				<Particle m="1" type="0"/>
				<Particle m="1" type="0"/>
			</Particles>
		</Force>
	</Forces>
</System>
